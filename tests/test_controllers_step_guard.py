"""The checked Controller.step cannot be poisoned: huge inputs and laws that overflow are refused
with the state as it was, an exception inside a step rolls it back, and two threads stepping
one controller are serialised (each t accepted once, the single-threaded torques)."""

from __future__ import annotations

import sys
import threading

import numpy as np
import pinocchio as pin
import pytest

import ptc_ndof
from ptc_ndof.controllers import CONTROLLERS, make_controller
from ptc_ndof.controllers.contract import INPUT_LIMIT
from ptc_ndof.errors import ControllerInputError


@pytest.fixture(scope="module")
def panda() -> ptc_ndof.Robot:
    return ptc_ndof.load_robot("panda")


@pytest.fixture(scope="module")
def arm() -> ptc_ndof.Robot:
    return ptc_ndof.load_robot("two-link")


def _params(name: str, **extra: object) -> dict[str, object]:
    return {**({"Tc": 1.0} if CONTROLLERS[name].takes_Tc else {}), **extra}


def _inputs(robot: ptc_ndof.Robot, k: int, dt: float = 1e-3) -> tuple:
    """Sample k of a smooth tracking run: t, q, v, q_ref, v_ref, a_ref."""
    t, j = k * dt, np.arange(robot.nv)
    q = robot.q_home + 0.02 * np.sin(3.0 * t + j)
    v = 0.06 * np.cos(3.0 * t + j)
    q_ref = robot.q_home + 0.3 * np.sin(t + j)
    return t, q, v, q_ref, 0.3 * np.cos(t + j), -0.3 * np.sin(t + j)


def _twins(robot, name, **extra):
    return (make_controller(name, robot, **_params(name, **extra)) for _ in range(2))


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_huge_inputs_are_refused_and_the_next_call_is_unaffected(panda, name):
    clean, hit = _twins(panda, name)
    z = np.zeros(7)
    with pytest.raises(ControllerInputError, match=r"q\[0\] = 1e\+308 is beyond"):
        hit.step(0.0, np.full(7, 1e308), z, z, z, z)  # the example, at the first step
    for k in range(6):
        args = _inputs(panda, k)
        np.testing.assert_array_equal(hit.step(*args), clean.step(*args))
    t, q, _v, q_ref, v_ref, a_ref = _inputs(panda, 6)
    for bad in (np.full(7, 1e200), np.full(7, -2.0 * INPUT_LIMIT)):
        with pytest.raises(ControllerInputError, match=r"v\[0\] = .* is beyond ±1e\+09"):
            hit.step(t, q, bad, q_ref, v_ref, a_ref)
    for k in range(6, 30):
        args = _inputs(panda, k)
        np.testing.assert_array_equal(hit.step(*args), clean.step(*args))
    np.testing.assert_array_equal(hit.diagnostics, clean.diagnostics)
    assert hit.J_hat == clean.J_hat


@pytest.mark.parametrize("backend", ["numba", "numpy"])
@pytest.mark.parametrize(
    ("name", "extra", "blow_up"),
    [
        # exp(|σ|) of the p = 1 reaching law overflows for |σ| > 710: a finite, allowed input
        ("ptsmc", {"p": 1.0, "k": 0.0}, {"v": 1e3}),
        # an absurd robust gain: τ ≈ 1e300 N·m runs; a 1000 rad error makes it inf
        ("ptc-rlc", {"k": 1e300, "critic": False}, {"q_ref": 1e3}),
        # an absurd learning rate: the Actor's weights overflow inside the step
        ("ptc-rlc", {"eta_a": 1e308, "critic": False}, {"v": 1e6}),
    ],
    ids=["ptsmc-exp", "ptc-rlc-tau", "ptc-rlc-weights"],
)
def test_a_law_that_overflows_is_refused_and_its_state_restored(arm, name, extra, blow_up, backend):
    clean, hit = _twins(arm, name, backend=backend, **extra)
    for k in range(20):
        args = _inputs(arm, k)
        np.testing.assert_array_equal(hit.step(*args), clean.step(*args))
    t, q, v, q_ref, v_ref, a_ref = _inputs(arm, 20)
    bad = {"q": q, "v": v, "q_ref": q_ref, "v_ref": v_ref, "a_ref": a_ref}
    for key, value in blow_up.items():
        bad[key] = bad[key] + value
    with np.errstate(all="ignore"), pytest.raises(ControllerInputError, match="overflows"):
        hit.step(t, *bad.values())
    for k in range(20, 40):
        args = _inputs(arm, k)
        np.testing.assert_array_equal(hit.step(*args), clean.step(*args))
    np.testing.assert_array_equal(hit.diagnostics, clean.diagnostics)


def test_an_exception_inside_a_step_rolls_it_back(arm, monkeypatch):
    clean, hit = _twins(arm, "ptc-rlc")
    real, fail = pin.rnea, []

    def rnea(*args):  # raises once, after the control kernel has changed the state
        if fail:
            fail.clear()
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(pin, "rnea", rnea)  # the fused step is built on the first call
    for k in range(30):
        args = _inputs(arm, k)
        if k == 12:
            fail.append(True)
            with pytest.raises(KeyboardInterrupt):
                hit.step(*args)
        np.testing.assert_array_equal(hit.step(*args), clean.step(*args))
    assert hit.J_hat == clean.J_hat


@pytest.mark.parametrize(
    ("name", "backend"),
    [("ptc-rlc", "numba"), ("ptc-rlc", "numpy"), ("ntsmc", "numba"), ("ctpd", None)],
)
def test_threads_step_each_t_once_with_the_single_threaded_torque(arm, name, backend):
    extra = {} if backend is None else {"backend": backend}
    single, shared = _twins(arm, name, **extra)
    steps = 1000
    inputs = [_inputs(arm, k) for k in range(steps)]
    expected = [single.step(*args) for args in inputs]
    accepted: list[tuple[int, np.ndarray]] = []
    errors: list[BaseException] = []

    def run() -> None:
        try:
            for k, args in enumerate(inputs):
                try:
                    accepted.append((k, shared.step(*args)))
                except ControllerInputError as exc:
                    assert "does not follow" in str(exc)
        except BaseException as exc:  # pragma: no cover  (reported below)
            errors.append(exc)

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # switch threads as often as the interpreter can
    try:
        threads = [threading.Thread(target=run) for _ in range(4)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    finally:
        sys.setswitchinterval(interval)
    assert errors == []
    assert sorted(k for k, _ in accepted) == list(range(steps))  # each t once
    for k, tau in accepted:
        np.testing.assert_array_equal(tau, expected[k])
