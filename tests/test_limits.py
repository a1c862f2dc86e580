"""Bounded resources: memory estimates before allocating, log decimation, zip bombs.

Every limit is lowered through its environment variable so the tests stay small and fast.
"""

from __future__ import annotations

import importlib
import json
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

from ptc_ndof import Scenario, load_robot, metrics
from ptc_ndof.cli import main
from ptc_ndof.errors import ParameterError, ResourceLimitError, ResultFileError
from ptc_ndof.laws.surface import DelayBuffer
from ptc_ndof.plant import PlantParams, make_plant
from ptc_ndof.simulation.result import FORMAT, Result
from ptc_ndof.support.limits import MEMORY_ENV, format_bytes, max_memory, parse_size


def _cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    code = main(["run", "--quiet", *argv])
    return code, capsys.readouterr().err


# -- limits ---------------------------------------------------------------------------------


def test_sizes_parse_and_print() -> None:
    assert parse_size("4G") == 4 * 2**30
    assert parse_size("500M") == 500 * 2**20
    assert parse_size("1e9") == 1e9
    assert format_bytes(7.3 * 2**40) == "7.3 TiB"
    with pytest.raises(ParameterError, match="8G"):
        parse_size("lots")


def test_max_memory_follows_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(MEMORY_ENV, raising=False)
    assert max_memory() == 4 * 2**30
    monkeypatch.setenv(MEMORY_ENV, "1M")
    assert max_memory() == 2**20


# -- runs: one line instead of MemoryError / OverflowError -------------------------------------


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--duration", "1e9"], "of logs"),
        (["--dt", "1e-12", "--duration", "1"], "of logs"),
        (["--Tc", "1e6", "--duration", "1"], "delay buffers"),
        (["--plant", "delay_steps=1e9", "--duration", "1"], "delay line"),
        (["--duration", "1e300", "--dt", "1e-300"], "steps"),
    ],
)
def test_cli_refuses_runs_that_do_not_fit(
    capsys: pytest.CaptureFixture[str], argv: list[str], words: str
) -> None:
    code, err = _cli(capsys, *argv)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "would need" in err and words in err


def test_api_refuses_before_allocating() -> None:
    with pytest.raises(ResourceLimitError, match="TiB of logs; shorten it or log every"):
        Scenario(duration=1e9).build()
    with pytest.raises(ResourceLimitError, match="delay buffers"):
        Scenario(Tc=1e6, duration=1.0).build()


def test_max_memory_option_lowers_the_limit_for_one_command(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv(MEMORY_ENV, raising=False)
    code, err = _cli(capsys, "--duration", "5", "--max-memory", "64k")
    assert code == 2 and "the limit is 64 KiB" in err
    assert MEMORY_ENV not in __import__("os").environ  # restored after the command


def test_plant_delay_line_and_delay_buffer_are_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    robot = load_robot("two-link")
    with pytest.raises(ResourceLimitError, match="delay_steps = 1000000000"):
        make_plant(robot, PlantParams(delay_steps=10**9), 1e-3)
    monkeypatch.setenv(MEMORY_ENV, "1M")
    with pytest.raises(ResourceLimitError, match="delay buffers"):
        DelayBuffer(2, 1e3, 1e-3)  # 1e6 samples × 2 joints × 2 buffers
    DelayBuffer(2, 1.5, 1e-3)  # the default Tc = 4.5 s fits easily


def test_bump_integral_of_a_huge_Tc_says_use_a_smaller_one() -> None:
    from ptc_ndof.laws.surface import DelayGain

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow RuntimeWarnings on the way
        with pytest.raises(ParameterError, match="use a smaller Tc"):
            DelayGain(1e308, 1.5)


# -- log decimation ---------------------------------------------------------------------------


def test_log_every_keeps_every_kth_step_of_the_same_run() -> None:
    full = Scenario(duration=1.0).run()
    every = Scenario(duration=1.0, log_every=10).run()
    assert every.t.size == 100 and every.meta["log_every"] == 10
    np.testing.assert_array_equal(every.t, full.t[::10])
    np.testing.assert_array_equal(every.q, full.q[::10])
    np.testing.assert_array_equal(every.tau, full.tau[::10])
    assert every.sample_dt == pytest.approx(0.01)
    # metrics use the time axis: e at t = 0.5 s is the same sample in both
    assert metrics.e_at(every, 0.5) == metrics.e_at(full, 0.5)
    assert metrics.e_at(every, 0.995) == pytest.approx(metrics.e_at(full, 0.99))
    assert metrics.torque_tv(every) <= metrics.torque_tv(full) * 1.01


def test_log_every_makes_a_long_run_fit(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(MEMORY_ENV, "8M")
    with pytest.raises(ResourceLimitError, match="log every k-th step"):
        Scenario(duration=200.0).build()  # 2e5 steps: 46 MB of logs
    Scenario(duration=200.0, log_every=100).build()  # 2000 rows and one chunk: 5 MB
    with pytest.raises(ParameterError, match="log_every"):
        Scenario(log_every=0)


def test_chunked_reference_gives_the_same_run(monkeypatch: pytest.MonkeyPatch) -> None:
    whole = Scenario(duration=0.7).run()
    monkeypatch.setattr(
        importlib.import_module("ptc_ndof.simulation.loop"), "_CHUNK", 200
    )  # 4 chunks
    chunked = Scenario(duration=0.7).run()
    assert chunked.equals(whole)


def test_cli_log_every(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code = main(["run", "--quiet", "--duration", "0.5", "--log-every", "5", "--out", str(tmp_path)])
    assert code == 0
    saved = Result.load(next(tmp_path.glob("*.npz")))
    assert saved.t.size == 100 and saved.meta["log_every"] == 5


# -- views and figures ------------------------------------------------------------------------


def test_view_frames_are_capped_by_the_samples() -> None:
    from ptc_ndof.viz.meshcat import capped_fps
    from ptc_ndof.viz.meshcat_scene import frame_indices

    t = np.arange(101) * 0.01  # 1 s, 100 Hz
    fps = capped_fps(t, 1e9)
    assert fps == pytest.approx(100.0)
    assert frame_indices(t, fps).size == 101
    assert capped_fps(t, 30.0) == 30.0


def test_figure_dpi_is_refused_before_rasterising(tmp_path: Path) -> None:
    from ptc_ndof.viz import plots

    fig = plots._canvas(6.0, 4.0)
    with pytest.raises(ResourceLimitError, match="use a smaller --dpi"):
        plots.save_figure(fig, tmp_path / "f.png", dpi=100000)
    assert not (tmp_path / "f.png").exists()


# -- Result.load ------------------------------------------------------------------------------


def _result(steps: int = 5, n: int = 2) -> Result:
    z = np.zeros((steps, n))
    return Result(
        t=np.arange(steps) * 1e-3,
        q=z,
        v=z,
        tau=z,
        q_ref=z,
        v_ref=z,
        e1=z,
        s=z,
        l_hat=z,
        J_hat=np.zeros(steps),
        bellman=z,
        step_time=np.zeros(steps),
        meta={"dt": 1e-3},
    )


def _write_npz(path: Path, arrays: dict[str, np.ndarray], meta: object) -> Path:
    np.savez_compressed(
        path, __format__=np.array(FORMAT), __meta__=np.array(json.dumps(meta)), **arrays
    )
    return path


def _arrays(result: Result) -> dict[str, np.ndarray]:
    from ptc_ndof.simulation.result import ARRAYS

    return {name: getattr(result, name) for name in ARRAYS}


def test_zip_bomb_is_refused_unread(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    arrays = _arrays(_result())
    arrays["t"] = np.zeros(2_000_000)  # 16 MB of zeros, ~16 kB compressed
    path = _write_npz(tmp_path / "bomb.npz", arrays, {"dt": 1e-3})
    assert path.stat().st_size < 200_000
    monkeypatch.setenv(MEMORY_ENV, "4M")
    with pytest.raises(ResultFileError, match="zip bomb"):
        Result.load(path)


def test_npy_header_claiming_a_huge_shape_is_refused(tmp_path: Path) -> None:
    path = _write_npz(tmp_path / "r.npz", _arrays(_result()), {"dt": 1e-3})
    header = np.lib.format.header_data_from_array_1_0(np.zeros(1))
    header["shape"] = (10**13,)
    fake = tmp_path / "t.npy"
    with open(fake, "wb") as f:
        np.lib.format.write_array_header_1_0(f, header)
        f.write(b"\0" * 8)
    with zipfile.ZipFile(path, "a") as archive:  # a second t.npy: the last one is read
        archive.write(fake, "t.npy")
    with pytest.raises(ResultFileError, match="declares 73 TiB"):
        Result.load(path)


@pytest.mark.parametrize("case", ["meta list", "short v", "string t", "2-D t"])
def test_inconsistent_files_are_result_file_errors(tmp_path: Path, case: str) -> None:
    arrays, meta = _arrays(_result()), {"dt": 1e-3}
    if case == "meta list":
        meta = [1, 2]
    elif case == "short v":
        arrays["v"] = arrays["v"][:3]
    elif case == "string t":
        arrays["t"] = np.array(["a", "b", "c", "d", "e"])
    else:
        arrays["t"] = np.zeros((5, 1))
    path = _write_npz(tmp_path / "bad.npz", arrays, meta)
    with pytest.raises(ResultFileError, match="not a valid ptc_ndof result"):
        Result.load(path)


def test_a_good_file_still_loads(tmp_path: Path) -> None:
    result = _result()
    assert Result.load(result.save(tmp_path / "ok.npz")).equals(result)
