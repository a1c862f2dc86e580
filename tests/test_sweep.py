"""Tests for ptc_ndof.sweep and ptc_ndof.studies: grid expansion, error rows, identical
metrics across backends, CSV round trip, the CLI and the missing-extra messages."""

from __future__ import annotations

import json
import math
import sys

import pytest

from ptc_ndof import cli
from ptc_ndof.errors import MissingDependencyError, ParameterError, UnknownNameError
from ptc_ndof.scenario import Scenario
from ptc_ndof.studies.paper import PAPER_Q0, run_study, seed_initial_state
from ptc_ndof.studies.sweep import TIMINGS, SweepTable, expand_grid, make_tasks, run_task, sweep

# 2 × 2 × 2 seeds; 1 s covers both Tc so e_at_Tc is defined. Seeds vary q0 (no noise here).
BASE = Scenario(duration=1.0, q0=PAPER_Q0)
GRID = {"Tc": [0.45, 0.9], "k": [5.0, 9.9]}
SEEDS = range(2)


def _metrics(table: SweepTable) -> list[dict]:
    """Rows without the timing columns, NaN made comparable."""
    return [
        {
            k: ("nan" if isinstance(v, float) and math.isnan(v) else v)
            for k, v in row.items()
            if k not in TIMINGS
        }
        for row in table.rows
    ]


@pytest.fixture(scope="module")
def serial() -> SweepTable:
    return sweep(BASE, GRID, seeds=SEEDS, backend="serial", prepare=seed_initial_state)


# --------------------------------------------------------------------------------------------
# grid → tasks (no simulation)
# --------------------------------------------------------------------------------------------


def test_expand_grid_order_and_singletons() -> None:
    combos = expand_grid({"Tc": [1, 2], "k": (5, 9.9, 20), "controller": "baseline"})
    assert len(combos) == 6
    assert combos[0] == {"Tc": 1, "k": 5, "controller": "baseline"}
    assert combos[1] == {"Tc": 1, "k": 9.9, "controller": "baseline"}  # last axis fastest
    assert combos[-1] == {"Tc": 2, "k": 20, "controller": "baseline"}
    assert expand_grid({}) == [{}]


def test_keys_route_to_scenario_controller_and_plant() -> None:
    tasks = make_tasks(
        BASE,
        {
            "Tc": [2.0],
            "eta_a": [50.0],
            "amplitude": [1.0],
            "plant.omega": [3.0],
            "controller.k": [20.0],
        },
        seeds=[4, 7],
    )
    assert len(tasks) == 2 and [t.seed for t in tasks] == [4, 7]
    task = tasks[1]
    assert task.changes["Tc"] == 2.0
    assert task.changes["controller_params"] == {"eta_a": 50.0, "k": 20.0}
    assert task.plant == {"amplitude": 1.0, "omega": 3.0}
    assert task.values == {
        "Tc": 2.0,
        "eta_a": 50.0,
        "amplitude": 1.0,
        "plant.omega": 3.0,
        "controller.k": 20.0,
    }


@pytest.mark.parametrize(
    ("grid", "seeds", "match"),
    [
        ({"tc": [1.0]}, range(1), "unknown grid key 'tc'"),
        ({"plant.gravity": [1.0]}, range(1), "unknown plant parameter 'gravity'"),
        ({"controller.kp": [1.0]}, range(1), "unknown parameter 'kp'"),
        ({"Tc": []}, range(1), "no values"),
        ({"seed": [1, 2]}, range(1), "seeds="),
        ({"amplitude": [1.0], "plant.amplitude": [2.0]}, range(1), "twice"),
        ({"Tc": [1.0]}, 3, "iterable"),
        ({"Tc": [1.0]}, [], "empty"),
        ({"Tc": [1.0]}, [-1], "≥ 0"),
    ],
)
def test_bad_grids_fail_before_running(grid: dict, seeds: object, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        sweep(BASE, grid, seeds=seeds, backend="serial")


def test_bad_backend_and_jobs() -> None:
    with pytest.raises(UnknownNameError, match="processes, serial, dask, ray"):
        sweep(BASE, GRID, backend="threads")
    with pytest.raises(ParameterError, match="n_jobs"):
        sweep(BASE, GRID, n_jobs=0)
    with pytest.raises(ParameterError, match="client"):
        sweep(BASE, GRID, backend="serial", client="tcp://x:1")


def test_seed_initial_state_is_deterministic() -> None:
    assert seed_initial_state(BASE) is BASE
    a, b = (seed_initial_state(BASE.with_params(seed=3)) for _ in range(2))
    assert a.q0 == b.q0 and a.q0 != PAPER_Q0
    assert max(abs(x - y) for x, y in zip(a.q0, PAPER_Q0, strict=True)) <= 0.1
    with pytest.raises(ParameterError, match="q0"):
        seed_initial_state(Scenario(seed=1))


# --------------------------------------------------------------------------------------------
# runs
# --------------------------------------------------------------------------------------------


def test_failing_runs_become_rows() -> None:
    base = Scenario(duration=0.3, dt=1e-2)
    table = sweep(base, {"k": [9.9, 1e5], "amplitude": [2.0, -1.0]}, backend="serial")
    status = {(r["k"], r["amplitude"]): r["status"] for r in table.rows}
    assert status == {
        (9.9, 2.0): "complete",
        (9.9, -1.0): "error",
        (1e5, 2.0): "diverged",
        (1e5, -1.0): "error",
    }
    bad = table.where(amplitude=-1.0).rows[0]
    assert "amplitude" in bad["error"] and math.isnan(bad["ss_rms"])
    diverged = table.where(k=1e5, amplitude=2.0).rows[0]
    assert "diverged" in diverged["error"] and 0 < diverged["t_end"] < 0.3
    good = table.where(k=9.9, amplitude=2.0).rows[0]
    assert good["error"] is None and math.isfinite(good["ss_rms"])
    assert good["t_end"] == pytest.approx(0.3)
    assert len(table.failed) == 3


def test_serial_table_shape(serial: SweepTable) -> None:
    assert len(serial) == 8 and not serial.failed
    assert [r["run"] for r in serial.rows] == list(range(8))
    assert serial.params == ("Tc", "k")
    assert serial.columns[:6] == ["run", "Tc", "k", "seed", "status", "error"]
    assert {"ss_rms", "e_at_Tc", "torque_tv", "wall_time", "t_end"} <= set(serial.columns)
    assert all(math.isfinite(r["e_at_Tc"]) for r in serial.rows)
    # the seed moves q0, so seeds differ; seed 0 is the paper's initial state
    same = serial.where(Tc=0.45, k=9.9)
    assert same.rows[0]["ss_rms"] != same.rows[1]["ss_rms"]
    stats = serial.aggregate("e_at_Tc", frame=False)  # the dicts (a DataFrame with pandas)
    assert len(stats) == 4 and all(s["n"] == 2 and s["std"] > 0 for s in stats)


def test_joblib_and_dask_match_serial(serial: SweepTable) -> None:
    distributed = pytest.importorskip("distributed")
    processes = sweep(
        BASE, GRID, seeds=SEEDS, backend="processes", n_jobs=2, prepare=seed_initial_state
    )
    assert _metrics(processes) == _metrics(serial)
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        done = []
        dask = sweep(
            BASE,
            GRID,
            seeds=SEEDS,
            backend="dask",
            client=client,
            prepare=seed_initial_state,
            progress=lambda i, n, row: done.append((i, n)),
        )
    assert _metrics(dask) == _metrics(serial)
    assert done[-1] == (8, 8)


def test_ray_matches_serial(serial: SweepTable) -> None:
    pytest.importorskip("ray")
    ray = sweep(BASE, GRID, seeds=SEEDS, backend="ray", n_jobs=2, prepare=seed_initial_state)
    assert _metrics(ray) == _metrics(serial)


def test_csv_round_trip(serial: SweepTable, tmp_path) -> None:
    bad = run_task(make_tasks(BASE, {"Tc": [-1.0], "k": [5.0]})[0])  # an error row
    table = SweepTable([*serial.rows, bad], serial.params)
    path = table.to_csv(tmp_path / "sub" / "sweep.csv")
    back = SweepTable.read_csv(path)
    assert back.params == ("Tc", "k")
    assert _metrics(back) == _metrics(table)
    assert back.rows[-1]["error"].startswith("ParameterError")


# --------------------------------------------------------------------------------------------
# optional dependencies
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("module", "backend", "extra"),
    [
        ("distributed", "dask", 'pip install "ptc-ndof[dask]"'),
        ("ray", "ray", 'pip install "ptc-ndof[ray]"'),
    ],
)
def test_missing_extra_names_it(monkeypatch, module: str, backend: str, extra: str) -> None:
    monkeypatch.setitem(sys.modules, module, None)  # import now raises ImportError
    with pytest.raises(MissingDependencyError) as info:
        sweep(BASE, GRID, backend=backend)
    assert extra in str(info.value)


def test_parquet_and_pandas_need_their_packages(monkeypatch, serial, tmp_path) -> None:
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(MissingDependencyError, match="pip install pyarrow"):
        serial.to_parquet(tmp_path / "s.parquet")
    with pytest.raises(MissingDependencyError, match="pip install pyarrow"):
        serial.save(tmp_path / "s.parquet")
    with pytest.raises(MissingDependencyError, match="pandas"):
        serial.to_pandas()


# --------------------------------------------------------------------------------------------
# CLI and studies
# --------------------------------------------------------------------------------------------


def test_cli_sweep_writes_csv(tmp_path, capsys) -> None:
    out = tmp_path / "sweep.csv"
    code = cli.main(
        [
            "sweep",
            "--param",
            "Tc=1,1.5",
            "--param",
            "amplitude=2,-1",
            "--duration",
            "0.3",
            "--seeds",
            "1",
            "--jobs",
            "1",
            "--backend",
            "serial",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "4 runs, 2 failed" in text and f"saved {out}" in text
    table = SweepTable.read_csv(out)
    assert [(r["Tc"], r["amplitude"], r["status"]) for r in table.rows] == [
        (1.0, 2.0, "complete"),
        (1.0, -1.0, "error"),
        (1.5, 2.0, "complete"),
        (1.5, -1.0, "error"),
    ]


def test_cli_sweep_json_and_errors(capsys) -> None:
    assert (
        cli.main(
            [
                "sweep",
                "--param",
                "controller=ptc-rlc,baseline",
                "--duration",
                "0.2",
                "--seeds",
                "2",
                "--backend",
                "serial",
                "--json",
                "--quiet",
            ]
        )
        == 0
    )
    rows = json.loads(capsys.readouterr().out)
    assert [(r["controller"], r["seed"]) for r in rows] == [
        ("ptc-rlc", 0),
        ("ptc-rlc", 1),
        ("baseline", 0),
        ("baseline", 1),
    ]
    assert rows[0]["e_at_Tc"] is None  # NaN (run shorter than Tc) → null
    assert cli.main(["sweep", "--param", "tc=1", "--backend", "serial", "--quiet"]) == 2
    assert "unknown grid key 'tc'" in capsys.readouterr().err


def test_study_writes_csv_and_figure(tmp_path, capsys) -> None:
    code = cli.main(
        [
            "study",
            "tc",
            "--out",
            str(tmp_path),
            "--duration",
            "1.2",
            "--values",
            "1",
            "--controllers",
            "ptc-rlc",
            "--seeds",
            "2",
            "--backend",
            "serial",
            "--quiet",
        ]
    )
    assert code == 0
    assert "ptc-rlc" in capsys.readouterr().out
    assert (tmp_path / "study_tc.png").stat().st_size > 10_000
    table = SweepTable.read_csv(tmp_path / "study_tc.csv")
    assert [(r["controller"], r["Tc"], r["seed"]) for r in table.rows] == [
        ("ptc-rlc", 1.0, 0),
        ("ptc-rlc", 1.0, 1),
    ]
    with pytest.raises(UnknownNameError, match="tc, mismatch, disturbance"):
        run_study("nope", tmp_path)
