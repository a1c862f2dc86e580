"""User callables cannot reach the simulation's state: a disturbance gets copies of q and v,
a reference's ``sample`` a read-only copy of the time grid; what they return is checked
(finite, real, right shape) and quoted in a short one-line message."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from ptc_ndof import Scenario
from ptc_ndof.errors import DisturbanceError, TrajectoryError
from ptc_ndof.simulation.references import Reference, Sine

ENGINES = [
    "pinocchio",
    pytest.param(
        "mujoco",
        marks=pytest.mark.skipif(
            importlib.util.find_spec("mujoco") is None, reason="mujoco is not installed"
        ),
    ),
]


def quiet(t, q, v):
    return 0.1 * np.sin(t) * np.ones_like(v)


def zeroes_v(t, q, v):
    v[:] = 0.0
    return quiet(t, q, v)


def shifts_q(t, q, v):
    q += 1e-3
    return quiet(t, q, v)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize("writer", [zeroes_v, shifts_q])
def test_a_disturbance_writing_into_its_arguments_changes_nothing(engine, integrator, writer):
    plant = {"engine": engine, "integrator": integrator}
    if engine == "mujoco" and integrator == "rk4":
        pytest.skip("the MuJoCo engine has its own integrator")
    base = Scenario(duration=0.3, plant=plant, disturbance=quiet).run()
    written = Scenario(duration=0.3, plant=plant, disturbance=writer).run()
    assert written.meta["status"] == "complete"
    np.testing.assert_array_equal(written.q, base.q)
    np.testing.assert_array_equal(written.tau, base.tau)


def huge_text(t, q, v):
    return "x" * 5_000_000


def huge_error(t, q, v):
    raise RuntimeError("y" * 5_000_000)


def complex_values(t, q, v):
    return np.array([1 + 2j, 0j])


def booleans(t, q, v):
    return np.array([True, False])


def ragged(t, q, v):
    return [1.0, [2.0, 3.0]]


@pytest.mark.parametrize(
    ("fn", "fragment"),
    [
        (huge_text, "text, not numbers"),
        (huge_error, "RuntimeError: yyy"),
        (complex_values, "complex numbers"),
        (booleans, "booleans"),
        (ragged, "not an array of numbers"),
    ],
)
def test_a_bad_disturbance_return_is_one_short_line(fn, fragment):
    with pytest.raises(DisturbanceError) as info:
        Scenario(duration=0.05, disturbance=fn).run()
    message = str(info.value)
    assert fragment in message and fn.__name__ in message
    assert len(message) < 500 and "\n" not in message


class Mutating(Reference):
    """A reference whose ``sample`` writes into the time grid it is given."""

    def __init__(self) -> None:
        self.inner, self.n = Sine(np.zeros(2), 1.0, 1.0, [0.0, np.pi / 2]), 2

    def sample(self, t):
        out = self.inner.sample(t)
        t[:] = 0.0
        return out


def test_a_reference_cannot_write_into_the_time_grid():
    with pytest.raises(TrajectoryError, match="read-only"):
        Scenario(duration=0.05, reference=Mutating()).run()


def complex_ref(t):
    return np.array([[1j, 0], [0, 0], [0, 0]])


def text_ref(t):
    return "z" * 5_000_000


@pytest.mark.parametrize(
    ("fn", "fragment"),
    [(complex_ref, "complex numbers"), (text_ref, "text, not numbers")],
)
def test_a_bad_reference_return_is_one_short_line(fn, fragment):
    with pytest.raises(TrajectoryError) as info:
        Scenario(duration=0.05, reference=fn).run()
    message = str(info.value)
    assert fragment in message and fn.__name__ in message
    assert len(message) < 500 and "\n" not in message
