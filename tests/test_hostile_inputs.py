"""The one-line contract, by random hostile values (hypothesis) at every public entry point:

- the API (``Scenario(...).run()``, ``sweep``, ``tune``, ``benchmark``) either accepts a value
  or raises a :class:`~ptc_ndof.errors.PtcError` whose message is one line of at most 600
  characters, never another exception (a TypeError, a numpy error, a traceback from a
  dependency); ``tune`` and ``benchmark`` refuse before any run;
- the command line (``run``, ``sweep``, ``tune``, ``benchmark``) exits 0, or exits 2 with one
  line on stderr of at most 500 characters, and writes nothing where it was refused.

The examples are derandomized (the same on every run): :data:`EXAMPLES` per entry point and
option; docs/reliability.md counts them.
"""

from __future__ import annotations

import contextlib
import math
import shutil
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ptc_ndof import Scenario, cli
from ptc_ndof.errors import PtcError
from ptc_ndof.studies.benchmark import benchmark
from ptc_ndof.studies.sweep import sweep
from ptc_ndof.studies.tune import tune

EXAMPLES = 25
"""Hypothesis examples per entry point and option."""
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
API_CHARS, CLI_CHARS = 600, 500

# -- values no number, name or spec of the library accepts ------------------------------------
huge_text = st.just("9" * 3000)
not_numbers = st.one_of(
    st.text(max_size=12).filter(lambda s: _not_float(s)),
    st.booleans(),
    st.none(),
    st.complex_numbers(allow_nan=True, allow_infinity=True).filter(lambda z: z.imag != 0),
    st.lists(st.text(max_size=3), min_size=1, max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), min_size=1, max_size=2),
    st.binary(min_size=1, max_size=8),
    huge_text,
)
non_positive = st.one_of(
    st.floats(max_value=0.0), st.just(math.nan), st.just(-math.inf), st.integers(max_value=0)
)
bad_positive = st.one_of(non_positive, not_numbers, st.just(math.inf))
bad_count = st.one_of(
    st.integers(max_value=0),
    st.floats(allow_nan=True, allow_infinity=True),
    not_numbers,
)
bad_seed = st.one_of(
    st.integers(max_value=-1), st.integers(min_value=2**32), st.floats(), not_numbers
)
bad_name = st.one_of(
    st.text(min_size=1, max_size=16).filter(lambda s: s.strip() not in ("", ".")),
    st.integers(),
    huge_text,
)
bad_vector = st.one_of(
    st.lists(st.floats(allow_nan=False), min_size=3, max_size=5),  # the arm has 2 joints
    st.lists(st.just(math.nan), min_size=2, max_size=2),
    st.lists(st.just(math.inf), min_size=2, max_size=2),
    st.lists(st.text(max_size=3), min_size=2, max_size=2),
    st.lists(st.booleans(), min_size=2, max_size=2),
    st.just([[0.1, 0.2]]),
    not_numbers.filter(lambda v: v is not None),
)


def _not_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return True
    return False


def _one_line(exc: BaseException, limit: int) -> None:
    assert isinstance(exc, PtcError), f"{type(exc).__name__} is not a PtcError: {exc!r:.300}"
    message = str(exc)
    assert "\n" not in message, message[:600]
    assert 0 < len(message) <= limit, f"{len(message)} characters: {message[:300]}..."


def _contract(call) -> None:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            call()
    except PtcError as exc:
        _one_line(exc, API_CHARS)
    except Exception as exc:  # the contract: nothing but a PtcError
        pytest.fail(f"{type(exc).__name__} instead of a PtcError: {exc!r:.300}")


# -- the API ---------------------------------------------------------------------------------
SCENARIO_FIELDS = {
    "duration": bad_positive,
    "dt": bad_positive,
    "Tc": bad_positive,
    "nominal_mass_scale": bad_positive,
    "seed": bad_seed,
    "log_every": bad_count,
    "controller": bad_name,
    "reference": bad_name,
    "robot": bad_name,
    "true_robot": bad_name,
    "q0": bad_vector,
    "v0": bad_vector,
    "lock": st.lists(bad_name.filter(lambda v: isinstance(v, str)), min_size=1, max_size=2),
    "disturbance": not_numbers.filter(lambda v: v is not None),
    "controller_params": st.one_of(
        st.dictionaries(
            st.sampled_from(["k", "eps", "lam", "mu", "W_bar"]), bad_positive, min_size=1
        ),
        st.dictionaries(bad_name.filter(lambda v: isinstance(v, str)), st.floats(), min_size=1),
        not_numbers.filter(lambda v: v is not None),
    ),
    "plant": st.one_of(
        st.dictionaries(
            st.sampled_from(["viscous", "coulomb", "noise_q", "delay_steps", "torque_limit"]),
            st.one_of(not_numbers, st.floats(max_value=-1e-9)),
            min_size=1,
        ),
        st.dictionaries(bad_name.filter(lambda v: isinstance(v, str)), st.floats(), min_size=1),
    ),
}


@pytest.mark.parametrize("field", sorted(SCENARIO_FIELDS))
def test_scenario_run_keeps_the_contract(field) -> None:
    @SETTINGS
    @given(value=SCENARIO_FIELDS[field])
    def check(value):
        kwargs = {"duration": 0.02, field: value}
        _contract(lambda: Scenario(**kwargs).run())

    check()


@pytest.fixture()
def no_run(monkeypatch):
    """tune and benchmark refuse before any run: fail if one starts."""
    import ptc_ndof.studies.benchmark as bench
    import ptc_ndof.studies.tune.trials as trials

    monkeypatch.setattr(trials, "evaluate", lambda job: pytest.fail("a tune run started"))
    monkeypatch.setattr(
        bench, "get_backend", lambda name: lambda *a: pytest.fail("a benchmark run started")
    )


TUNE = {
    "trials": bad_count,
    "seed": bad_seed,
    "n_jobs": st.one_of(bad_count.filter(lambda v: v is not None), st.integers(min_value=1025)),
    "objective": bad_name.filter(lambda v: v not in ("balanced", "tracking")),
    "time_limit": st.one_of(non_positive, not_numbers.filter(lambda v: v is not None)),
    "space": st.one_of(
        st.dictionaries(
            st.sampled_from(["k", "lam", "eps"]),
            st.one_of(
                st.tuples(non_positive, st.floats()),
                st.tuples(st.floats(min_value=1, max_value=10), st.floats(max_value=0.5)),
                st.tuples(st.floats(min_value=1, max_value=2), st.floats(min_value=3), not_numbers),
                not_numbers,
            ),
            min_size=1,
        ),
        st.dictionaries(st.sampled_from(["dt", "Tc", "kk", "duration"]), st.just((1, 2))),
    ).filter(bool),
    "fixed": st.one_of(
        st.dictionaries(st.sampled_from(["k", "eps", "mu"]), bad_positive, min_size=1),
        st.dictionaries(st.sampled_from(["dt", "Tc", "nope"]), st.just(1.0), min_size=1),
    ),
}


@pytest.mark.parametrize("name", sorted(TUNE))
def test_tune_refuses_before_any_run(no_run, name) -> None:
    @SETTINGS
    @given(value=TUNE[name])
    def check(value):
        kwargs = {"trials": 2, "backend": "serial", "n_jobs": 1, name: value}
        with pytest.raises(PtcError) as info:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                tune(Scenario(duration=1.2, Tc=1.0), **kwargs)
        _one_line(info.value, API_CHARS)

    check()


BENCHMARK = {
    "robots": bad_name,
    "controllers": st.one_of(
        bad_name,
        st.builds(lambda v: f"ptc-rlc:k={v}", st.sampled_from(["abc", "-1", "nan", "1/2/3", ""])),
        st.builds(lambda k: f"ctpd:{k}=1", st.text(min_size=1, max_size=6)),
    ),
    "plants": st.one_of(
        bad_name,
        st.builds(
            lambda k, v: f"pinocchio:{k}={v}",
            st.sampled_from(["viscous", "coulomb", "delay_steps", "noise_q", "armature"]),
            st.sampled_from(["abc", "-1", "nan", "inf", "true", "1/2/3", ""]),
        ),
    ),
    "references": bad_name,
    "duration": bad_positive,
    "dt": bad_positive,
    "seed": bad_seed,
    "trials": bad_count,
    "n_jobs": bad_count.filter(lambda v: v is not None),
    "time_limit": st.one_of(non_positive, not_numbers.filter(lambda v: v is not None)),
}


@pytest.mark.parametrize("name", sorted(BENCHMARK))
def test_benchmark_refuses_before_any_run(no_run, name) -> None:
    @SETTINGS
    @given(value=BENCHMARK[name])
    def check(value):
        kwargs = {"robots": "two-link", "duration": 0.05, "backend": "serial", name: value}
        with pytest.raises(PtcError) as info:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                benchmark(**kwargs)
        _one_line(info.value, API_CHARS)

    check()


SWEEP = {
    "grid": st.one_of(
        st.dictionaries(bad_name.filter(lambda v: isinstance(v, str)), st.just([1]), min_size=1),
        st.dictionaries(st.sampled_from(["Tc", "k"]), st.just([]), min_size=1),
        not_numbers.filter(lambda v: not isinstance(v, dict)),
    ),
    "seeds": st.one_of(st.lists(bad_seed, min_size=1, max_size=2), st.integers(), st.just([])),
    "n_jobs": st.one_of(
        st.integers(max_value=-2),
        st.just(0),
        st.floats(),
        not_numbers.filter(lambda v: v is not None),
    ),
    "backend": bad_name,
    "time_limit": st.one_of(non_positive, not_numbers.filter(lambda v: v is not None)),
}


@pytest.mark.parametrize("name", sorted(SWEEP))
def test_sweep_keeps_the_contract(name) -> None:
    @SETTINGS
    @given(value=SWEEP[name])
    def check(value):
        kwargs = {"grid": {"Tc": [1.0]}, "backend": "serial", name: value}
        _contract(lambda: sweep(Scenario(duration=0.02, controller="ctpd"), **kwargs))

    check()


# -- the command line ----------------------------------------------------------------------
HOSTILE_TEXT = st.one_of(
    st.sampled_from(
        [
            "nan",
            "inf",
            "-inf",
            "-1",
            "0",
            "-0",
            "1e309",
            "-1e308",
            "abc",
            "",
            " ",
            "1,2,3",
            "true",
            "4294967296",
            "1e-320",
            "0x10",
            "１",
            "None",
            "[1, 2]",
            "9" * 10_000,
        ]
    ),
    st.text(max_size=10),
)
CLI_OPTIONS = {
    "run": [
        "--dt",
        "--Tc",
        "--duration",
        "--mass-scale",
        "--seed",
        "--q0",
        "--v0",
        "--log-every",
        "--max-velocity",
        "--max-error",
        "--max-memory",
        "--controller",
        "--reference",
        "--robot",
        "--lock",
        "--true-robot",
        "--disturbance",
        "--param k=",
        "--plant viscous=",
        "--plant delay_steps=",
        "--plant torque_limit=",
    ],
    "sweep": ["--param Tc=", "--param k=", "--seeds", "--jobs", "--backend", "--time-limit"],
    "tune": ["--trials", "--tune-seed", "--n-jobs", "--objective", "--fix", "--time-limit"],
    "benchmark": [
        "--robots",
        "--controllers",
        "--plants",
        "--references",
        "--duration",
        "--seed",
        "--trials",
        "--jobs",
        "--time-limit",
        "--figure",
    ],
}
BASE = {
    "run": ["run", "--duration", "0.02", "--quiet"],
    "sweep": [
        "sweep",
        "--controller",
        "ctpd",
        "--duration",
        "0.02",
        "--backend",
        "serial",
        "--quiet",
    ],
    "tune": [
        "tune",
        "--duration",
        "1.2",
        "--Tc",
        "1",
        "--trials",
        "1",
        "--backend",
        "serial",
        "--quiet",
    ],
    "benchmark": [
        "benchmark",
        "--robots",
        "two-link",
        "--controllers",
        "ctpd",
        "--duration",
        "0.02",
        "--backend",
        "serial",
        "--quiet",
    ],
}
_UNSAFE = {  # values that parse as valid and would make a long run
    "--duration": lambda x: x > 1.0,
    "--dt": lambda x: 0 < x < 1e-4,
    "--trials": lambda x: 2 < x <= 300_000,  # more: refused by the memory limit
    "--log-every": lambda x: False,
}


def _safe(option: str, text: str) -> bool:
    check = _UNSAFE.get(option)
    if check is None:
        return True
    try:
        return not check(float(text))
    except (ValueError, OverflowError):
        return True


@pytest.mark.parametrize(
    ("command", "option"),
    [(command, option) for command, options in CLI_OPTIONS.items() for option in options],
)
def test_cli_exits_0_or_2_with_one_line(command, option, tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("PTC_NDOF_RUN_TIME_LIMIT", "30")

    @SETTINGS
    @given(text=HOSTILE_TEXT.filter(lambda t: _safe(option, t)))
    def check(text):
        for path in tmp_path.iterdir():  # what an accepted value wrote
            path.unlink() if path.is_file() else shutil.rmtree(path)
        flag, _, prefix = option.partition(" ")
        argv = [*BASE[command], flag, prefix + text] if prefix else [*BASE[command], flag, text]
        with warnings.catch_warnings(), contextlib.redirect_stdout(None):
            warnings.simplefilter("ignore")
            code = cli.main(argv)
        err = [line for line in capsys.readouterr().err.splitlines() if "warning:" not in line]
        assert code in (0, 2), (code, argv[-2:], err[-3:])
        if code == 2:
            assert len(err) == 1, err[:4]
            assert err[0].startswith("ptc-ndof") and len(err[0]) <= CLI_CHARS, err[0][:300]
            assert list(tmp_path.iterdir()) == [], list(tmp_path.iterdir())

    check()


def test_the_counts_docs_reliability_states() -> None:
    """docs/reliability.md states how many hostile inputs this file feeds; keep it true."""
    from pathlib import Path

    entry_points = len(SCENARIO_FIELDS) + len(TUNE) + len(BENCHMARK) + len(SWEEP)
    cli_options = sum(len(v) for v in CLI_OPTIONS.values())
    total = (entry_points + cli_options) * EXAMPLES
    text = (Path(__file__).parents[1] / "docs" / "reliability.md").read_text(encoding="utf-8")
    assert f"{total} random hostile inputs" in text, total
    assert np.isfinite(total)
