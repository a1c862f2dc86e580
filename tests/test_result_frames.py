"""Result.to_pandas / to_xarray (long format with the URDF joint names; optional dependencies),
short reprs of Result and Robot, and SweepTable.aggregate as a DataFrame."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof.errors import MissingDependencyError
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.result_frames import JOINT_COLUMNS, STEP_COLUMNS
from ptc_ndof.studies.sweep import SweepTable


@pytest.fixture(scope="module")
def run() -> ptc_ndof.Result:
    return Scenario(duration=1.0, Tc=0.6).run()


def test_to_pandas_is_long_format_with_joint_names(run):
    pytest.importorskip("pandas")
    df = run.to_pandas()
    T, n = run.t.size, run.n
    assert df.shape == (T * n, 2 + len(JOINT_COLUMNS) + len(STEP_COLUMNS))
    assert list(df.columns) == ["t", "joint", *JOINT_COLUMNS, *STEP_COLUMNS]
    assert list(df["joint"].cat.categories) == ["joint1", "joint2"]
    wide = df.pivot(index="t", columns="joint", values="e1")
    np.testing.assert_array_equal(wide[["joint1", "joint2"]].to_numpy(), run.e1)
    np.testing.assert_array_equal(df["q"].to_numpy().reshape(T, n), run.q)  # revolute: q itself
    np.testing.assert_array_equal(df["J_hat"].to_numpy()[::n], run.J_hat)
    assert df.attrs["meta"]["controller"] == "ptc-rlc" and df.attrs["units"]["tau"] == "N·m"


def test_to_xarray_has_time_and_joint_dimensions(run, tmp_path):
    pytest.importorskip("xarray")
    ds = run.to_xarray()
    assert dict(ds.sizes) == {"t": run.t.size, "joint": run.n}
    assert list(ds["joint"].values) == ["joint1", "joint2"]
    assert set(ds.data_vars) == {*JOINT_COLUMNS, *STEP_COLUMNS}
    assert ds["tau"].dims == ("t", "joint") and ds["J_hat"].dims == ("t",)
    np.testing.assert_array_equal(ds["tau"].sel(joint="joint2").values, run.tau[:, 1])
    assert ds["tau"].attrs["units"] == "N·m" and ds.attrs["controller"] == "ptc-rlc"
    assert '"joint_names"' in ds.attrs["meta_json"]


def test_conversions_name_the_missing_package(run, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(MissingDependencyError, match="pip install pandas"):
        run.to_pandas()
    with pytest.raises(MissingDependencyError, match="pip install xarray"):
        run.to_xarray()


def test_reprs_are_short(run, panda):
    text = repr(run)
    assert len(text.splitlines()) == 1 and len(text) < 200
    assert "ptc-rlc" in text and "two-link" in text and "1000 steps" in text
    text = repr(panda)
    assert len(text.splitlines()) == 1 and len(text) < 300
    assert "panda_joint1" in text and "panda_joint7" in text and "nv=7" in text


def _table() -> SweepTable:
    rows = [
        {"run": i, "Tc": tc, "seed": s, "status": "complete", "ss_rms": 0.1 * tc + 0.01 * s}
        for i, (tc, s) in enumerate((tc, s) for tc in (1.0, 2.0) for s in (0, 1, 2))
    ]
    return SweepTable(rows, ("Tc",))


def test_aggregate_is_a_dataframe_with_pandas():
    pd = pytest.importorskip("pandas")
    stats = _table().aggregate("ss_rms")
    assert isinstance(stats, pd.DataFrame)
    assert list(stats.columns) == ["Tc", "n", "failed", "mean", "std", "min", "max"]
    assert stats["Tc"].tolist() == [1.0, 2.0] and stats["n"].tolist() == [3, 3]
    np.testing.assert_allclose(stats["mean"], [0.11, 0.21])
    np.testing.assert_allclose(stats["std"], [0.01, 0.01])
    records = _table().aggregate("ss_rms", frame=False)
    assert isinstance(records, list) and records[0]["mean"] == pytest.approx(0.11)


def test_aggregate_without_pandas_is_the_list(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    stats = _table().aggregate("ss_rms")
    assert isinstance(stats, list) and [s["Tc"] for s in stats] == [1.0, 2.0]
    with pytest.raises(MissingDependencyError, match="pandas"):
        _table().aggregate("ss_rms", frame=True)
