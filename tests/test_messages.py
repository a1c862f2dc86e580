"""Wrong or leaking messages: one line naming the real cause, API and CLI.

URDFs with NaN numbers, zero axes, absurd masses, foreign encodings, detached loops, deep
trees and large files; gains given as booleans or 2-D lists; a huge Tc; a reference that
calls ``sys.exit`` or runs out of memory; the offline HTML export without a meshcat server.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from ptc_ndof import Scenario, load_robot
from ptc_ndof.cli import main
from ptc_ndof.errors import (
    ParameterError,
    ResourceLimitError,
    RobotLoadError,
    ShapeError,
    TrajectoryError,
    URDFError,
)
from ptc_ndof.model import check_urdf
from ptc_ndof.simulation.references import Reference
from ptc_ndof.support.limits import DEPTH_ENV, URDF_SIZE_ENV


def _link(name: str, mass: str = "1.0", inertial: bool = True) -> str:
    if not inertial:
        return f'<link name="{name}"/>'
    return (
        f'<link name="{name}"><inertial><origin xyz="0 0 0.1"/><mass value="{mass}"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
        "</link>"
    )


def _joint(
    name: str,
    parent: str,
    child: str,
    *,
    axis: str = "0 0 1",
    origin: str = "0 0 0.2",
    effort: str = "10",
    lower: str = "-1",
    upper: str = "1",
) -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
        f'<child link="{child}"/><origin xyz="{origin}"/><axis xyz="{axis}"/>'
        f'<limit lower="{lower}" upper="{upper}" effort="{effort}" velocity="2"/></joint>'
    )


def _arm(
    j1: dict[str, str] | None = None,
    l1: dict[str, object] | None = None,
    l2: dict[str, object] | None = None,
    extra: str = "",
) -> str:
    return (
        '<robot name="r">'
        + _link("base")
        + _link("l1", **(l1 or {}))
        + _link("l2", **(l2 or {}))
        + _joint("j1", "base", "l1", **(j1 or {}))
        + _joint("j2", "l1", "l2")
        + extra
        + "</robot>"
    )


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    path = tmp_path / f"{name}.urdf"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


BAD_URDFS = {
    "nan axis": (_arm(j1={"axis": "0 nan 1"}), '<axis xyz="0 nan 1"> must be 3 finite'),
    "nan origin": (_arm(j1={"origin": "0 nan 1"}), '<origin xyz="0 nan 1"> must be 3 finite'),
    "nan effort": (_arm(j1={"effort": "nan"}), '<limit effort="nan"> must be 1 finite'),
    "zero axis": (_arm(j1={"axis": "0 0 0"}), "joint 'j1' has the zero axis"),
    "mass 1e308": (_arm(l1={"mass": "1e308"}), "has mass 1e+308 kg, more than any arm link"),
    "lower > upper": (_arm(j1={"lower": "1", "upper": "-1"}), "lower limit 1 > upper limit -1"),
    "detached loop": (
        _arm(extra=_link("a") + _link("b") + _joint("ja", "a", "b") + _joint("jb", "b", "a")),
        "links 'a', 'b' are not connected",
    ),
}


@pytest.mark.parametrize("case", list(BAD_URDFS))
def test_bad_urdf_is_one_clear_error(tmp_path: Path, case: str) -> None:
    text, fragment = BAD_URDFS[case]
    path = _write(tmp_path, case.replace(" ", "_").replace(">", "gt"), text)
    with pytest.raises(URDFError) as info:
        load_robot(str(path))
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_cli_nan_axis_and_cycle_are_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for case in ("nan axis", "detached loop"):
        path = _write(tmp_path, case.replace(" ", "_"), BAD_URDFS[case][0])
        assert main(["run", "--quiet", "--robot", str(path), "--duration", "0.05"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and BAD_URDFS[case][1] in err
        assert "no actuated" not in err and "not initialized" not in err


def test_foreign_encodings_are_refused_with_the_conversion(tmp_path: Path) -> None:
    head = '<?xml version="1.0" encoding="ISO-8859-1"?>\n'
    latin = _write(tmp_path, "latin", (head + _arm().replace("l1", "lé1")).encode("latin-1"))
    with pytest.raises(URDFError, match=r'declares encoding="ISO-8859-1".*iconv -f ISO-8859-1'):
        check_urdf(latin)
    utf16 = _write(tmp_path, "utf16", _arm().encode("utf-16"))
    with pytest.raises(URDFError, match="encoded in UTF-16"):
        check_urdf(utf16)


def test_utf8_with_accents_still_loads(tmp_path: Path) -> None:
    head = '<?xml version="1.0" encoding="UTF-8"?>\n'
    path = _write(tmp_path, "accents", head + _arm().replace("l1", "lé1"))
    assert load_robot(str(path)).nv == 2


def test_deep_tree_is_refused_before_pinocchio(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    links = [_link(f"l{i}") for i in range(31)]
    joints = [_joint(f"j{i}", f"l{i}", f"l{i + 1}") for i in range(30)]
    path = _write(tmp_path, "deep", '<robot name="deep">' + "".join(links + joints) + "</robot>")
    monkeypatch.setenv(DEPTH_ENV, "20")
    with pytest.raises(URDFError, match=f"deeper than 20 links.*{DEPTH_ENV}"):
        check_urdf(path)
    monkeypatch.setenv(DEPTH_ENV, "40")
    check_urdf(path, warn=False)


def test_large_file_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(tmp_path, "big", _arm())
    monkeypatch.setenv(URDF_SIZE_ENV, "0.0001")  # 100 bytes
    with pytest.raises(URDFError, match=f"MB limit.*{URDF_SIZE_ENV}"):
        load_robot(str(path))
    assert main(["run", "--quiet", "--robot", str(path), "--duration", "0.05"]) == 2
    assert "MB limit" in capsys.readouterr().err


def test_link_without_inertial_fails_in_the_gain_designer_with_the_cause(tmp_path: Path) -> None:
    path = _write(tmp_path, "massless", _arm(l1={"inertial": False}, l2={"inertial": False}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(RobotLoadError, match=r"M\(q\).*joint 'j1'.*without <inertial>") as info:
            Scenario(robot=str(path), duration=0.05).build()
    assert "must be finite" not in str(info.value)


# -- numbers ------------------------------------------------------------------------------------


def test_booleans_are_not_gains_or_plant_numbers(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ParameterError, match="k must be a number"):
        Scenario(duration=0.05, controller_params={"k": True}).build()
    with pytest.raises(ParameterError, match="amplitude must be a number"):
        Scenario(duration=0.05, plant={"amplitude": True}).build()
    assert main(["run", "--quiet", "--duration", "0.05", "--param", "k=true"]) == 2
    assert "k must be a number" in capsys.readouterr().err


def test_two_dimensional_gain_says_1d() -> None:
    with pytest.raises(ShapeError, match="k must be 1-D") as info:
        Scenario(duration=0.05, controller_params={"k": [[1, 2]]}).build()
    assert "but the robot has" not in str(info.value)


def test_negative_delay_steps_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--quiet", "--duration", "0.05", "--plant", "delay_steps=-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "delay_steps must be an integer ≥ 0" in err


def test_huge_Tc_is_told_to_be_smaller(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--quiet", "--duration", "0.05", "--Tc", "1e308"]) == 2
    err = capsys.readouterr().err
    assert "larger Tc" not in err and ("smaller Tc" in err or "would need" in err)
    assert "RuntimeWarning" not in err


# -- user code ---------------------------------------------------------------------------------


def _exits(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    raise SystemExit(3)


class _Hungry(Reference):
    n = 2

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
        raise MemoryError("cannot allocate")


def test_reference_calling_sys_exit_is_reported() -> None:
    with pytest.raises(TrajectoryError, match=r"called sys.exit\(3\)"):
        Scenario(reference=_exits, duration=0.05).run()


def test_cli_reference_calling_sys_exit_is_reported(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ref = tmp_path / "ref.py"
    ref.write_text("import sys\n\ndef f(t):\n    sys.exit(3)\n", encoding="utf-8")
    code = main(["run", "--quiet", "--duration", "0.05", "--reference", f"{ref}:f"])
    err = capsys.readouterr().err
    assert code == 2 and "sys.exit(3)" in err
    top = tmp_path / "top.py"
    top.write_text("import sys\nsys.exit(4)\n", encoding="utf-8")
    code = main(["run", "--quiet", "--duration", "0.05", "--reference", f"{top}:f"])
    assert code == 2 and "SystemExit" in capsys.readouterr().err


def test_out_of_memory_in_the_reference_is_not_blamed_on_it() -> None:
    with pytest.raises(ResourceLimitError, match="out of memory while sampling"):
        Scenario(reference=_Hungry(), duration=0.05).run()


# -- offline HTML ------------------------------------------------------------------------------


def test_html_export_needs_no_meshcat_server(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import meshcat.visualizer
    import pinocchio as pin

    from ptc_ndof.viz import meshcat as mc

    def no_server(*args: object, **kwargs: object) -> None:
        raise AssertionError("the offline export started a meshcat server")

    monkeypatch.setattr(meshcat.visualizer, "ViewerWindow", no_server)
    model = load_robot("two-link").model
    t = np.linspace(0.0, 1.0, 11)
    q = np.stack([pin.neutral(model) + 0.1 * k for k in range(11)])
    path = mc.save_html_model(model, None, t, q, tmp_path / "view.html", fps=1e9)
    html = path.read_text(encoding="utf-8")
    assert "MeshCat.Viewer" in html and "handle_command" in html
