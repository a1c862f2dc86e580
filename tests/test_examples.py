"""Every script in examples/ runs top to bottom (as ``python examples/<name>.py``) with a short
duration, finishes, prints sane numbers and writes its files."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TIMEOUT = 300  # s, generous: the runs themselves take seconds, imports and compilation more


def _run(name: str, *args: str, cwd: Path) -> str:
    """Run an example as a script; return its stdout (fail with its stderr)."""
    env = {**os.environ, "CI": "1"}  # no progress bars
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        check=False,
    )
    assert proc.returncode == 0, f"{name} failed:\n{proc.stdout}\n{proc.stderr[-4000:]}"
    return proc.stdout


def _table(out: str, first: str) -> dict[str, list[float]]:
    """Rows of a printed table after the header line starting with ``first``: label → numbers."""
    lines = out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(first))
    rows = {}
    for line in lines[start + 1 :]:
        parts = line.split()
        numbers = []
        while parts:
            try:
                numbers.insert(0, float(parts[-1]))
            except ValueError:
                break
            parts.pop()
        if not numbers or not parts:
            break
        rows[" ".join(parts)] = numbers
    return rows


def test_every_example_is_tested():
    tested = {
        "paper_2dof_comparison.py",
        "panda_tracking.py",
        "your_own_urdf.py",
        "dof_scaling.py",
        "meshcat_animation.py",
        "own_loop_mujoco.py",
        "own_loop.py",
    }
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_own_loop_is_the_library_loop(tmp_path):
    """Stepping the controller and the plant by hand gives simulate()'s final error (the
    number docs/getting-started.md shows for 10 s)."""
    from ptc_ndof import Scenario

    out = _run("own_loop.py", "2", cwd=tmp_path)
    error = float(out.split(":")[-1].split()[0])
    final = float(Scenario(duration=2.0).run().error_norm[-1])
    assert error == pytest.approx(final, rel=1e-2)


def test_own_loop_mujoco(tmp_path):
    """(Compared with the library's MuJoCo plant in tests/test_controllers_step_contract.py.)"""
    pytest.importorskip("mujoco")
    out = _run("own_loop_mujoco.py", "6", cwd=tmp_path)
    error = float(out.split(":")[-1].split()[0])
    assert 0 < error < 0.02  # tracking after Tc = 4.5 s despite the unknown damping


def test_paper_2dof_comparison(tmp_path):
    out = _run("paper_2dof_comparison.py", "--duration", "2", "--out", "figs", cwd=tmp_path)
    rows = _table(out, "controller")
    assert set(rows) == {"PTC-RLC", "Baseline", "NTSMC"}
    ss_rms, tv = {k: v[0] for k, v in rows.items()}, {k: v[2] for k, v in rows.items()}
    assert all(0 < e < 0.5 for e in ss_rms.values())  # every controller converges from 0.7 rad
    assert tv["NTSMC"] > 100 * tv["PTC-RLC"]  # switching chatter vs a smooth law
    for png in ("tracking_joint1.png", "error_norm.png", "torques.png"):
        assert (tmp_path / "figs" / png).stat().st_size > 10_000


def test_panda_tracking(tmp_path):
    pytest.importorskip("example_robot_data")
    out = _run("panda_tracking.py", "--duration", "1.5", "--out", "panda.png", cwd=tmp_path)
    assert "7 joints" in out
    rows = _table(out, "controller")
    assert len(rows) == 3
    ss_rms = [v[0] for v in rows.values()]
    assert all(math.isfinite(e) and e < 2.0 for e in ss_rms)
    assert (tmp_path / "panda.png").stat().st_size > 10_000


def test_your_own_urdf_default_and_generated_chain(tmp_path):
    out = _run("your_own_urdf.py", "--duration", "1", cwd=tmp_path)
    assert "chain_6.urdf: 6 joints" in out
    metrics = {
        line.split()[0]: float(line.split()[1])
        for line in out.splitlines()
        if line.split() and line.split()[0] in ("ss_rms", "peak_torque")
    }
    assert 0 < metrics["ss_rms"] < 1.0 and math.isfinite(metrics["peak_torque"])

    from ptc_ndof.model import chain

    urdf = chain(3, path=tmp_path / "arm3.urdf")
    out = _run("your_own_urdf.py", str(urdf), "--duration", "0.5", cwd=tmp_path)
    assert "arm3.urdf: 3 joints" in out


def test_dof_scaling(tmp_path):
    out = _run(
        "dof_scaling.py", "--dofs", "2,5", "--duration", "0.2", "--out", "s.csv", cwd=tmp_path
    )
    lines = (tmp_path / "s.csv").read_text().splitlines()
    assert lines[0] == "dof,us_per_step,wall_us_per_step,ss_rms"
    assert [int(line.split(",")[0]) for line in lines[1:]] == [2, 5]
    for line in lines[1:]:
        us, wall = (float(x) for x in line.split(",")[1:3])
        assert 0 < us <= wall < 1e5  # the loop includes the controller
    assert "slope" in out


def test_meshcat_animation(tmp_path):
    out = _run(
        "meshcat_animation.py", "--duration", "0.5", "--fps", "10", "--out", "a.html", cwd=tmp_path
    )
    html = (tmp_path / "a.html").read_text(encoding="utf-8")
    assert len(html) > 800_000 and "new MeshCat.Viewer" in html and "set_animation" not in out
    assert "wrote a.html" in out
