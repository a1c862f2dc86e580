"""result.py: Result save/load round trips and the errors of bad result files."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from helpers import NOISY, synthetic

from ptc_ndof import Scenario
from ptc_ndof.errors import ResultFileError
from ptc_ndof.simulation.result import ARRAYS, Result


def test_save_load_round_trip_is_exact(tmp_path):
    r = synthetic()
    r.meta["params"] = {"k": [9.9, 9.9], "name": "x"}
    path = r.save(tmp_path / "run.npz")
    back = Result.load(path)
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(back, name), getattr(r, name))
    assert back.meta == r.meta and back.equals(r)


def test_load_rejects_foreign_and_truncated_files(tmp_path):
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, x=np.zeros(3))
    with pytest.raises(ResultFileError, match="not a ptc_ndof result"):
        Result.load(foreign)
    good = synthetic().save(tmp_path / "good.npz")
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:200])
    with pytest.raises(ResultFileError):
        Result.load(truncated)
    with pytest.raises(ResultFileError, match="no result file"):
        Result.load(tmp_path / "missing.npz")


def test_save_load_round_trips_exactly(tmp_path):
    result = Scenario(duration=0.5, plant=NOISY, seed=2).run()
    loaded = Result.load(result.save(tmp_path / "run"))
    assert loaded.equals(result)
    assert np.array_equal(loaded.step_time, result.step_time)
    for name in ("t", "q", "v", "tau", "e1", "s", "l_hat", "J_hat", "bellman"):
        assert getattr(loaded, name).dtype == getattr(result, name).dtype
    assert json.dumps(loaded.meta, sort_keys=True) == json.dumps(
        json.loads(json.dumps(result.meta)), sort_keys=True
    )


def test_bad_result_files_give_result_file_error(tmp_path):
    good = Scenario(duration=0.2).run().save(tmp_path / "good.npz")
    data = good.read_bytes()
    cases = {
        "truncated.npz": data[: len(data) // 2],
        "empty.npz": b"",
        "text.npz": b"not a zip file at all",
    }
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
        with pytest.raises(ResultFileError, match="truncated or not an npz"):
            Result.load(tmp_path / name)
    np.savez(tmp_path / "foreign.npz", x=np.zeros(3))
    with pytest.raises(ResultFileError, match="is not a ptc_ndof result"):
        Result.load(tmp_path / "foreign.npz")
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(tmp_path / "partial.npz", "w") as dst:
        for item in src.namelist():
            if item != "tau.npy":
                dst.writestr(item, src.read(item))
    with pytest.raises(ResultFileError, match=r"lacks arrays \['tau'\]"):
        Result.load(tmp_path / "partial.npz")
    with pytest.raises(ResultFileError, match="no result file"):
        Result.load(tmp_path / "missing.npz")
