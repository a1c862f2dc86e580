"""settle_time: a documented band (SETTLE_BAND), a hold requirement, checked inputs, and a
usable number on the flagship run (two-link, sine, Tc = 4.5 s)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ptc_ndof import metrics
from ptc_ndof.errors import ParameterError
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.result import ARRAYS, Result


def _result(norm: np.ndarray, dt: float = 0.1) -> Result:
    """A one-joint Result whose ‖e1‖ is ``norm``."""
    T = norm.size
    arrays = {name: np.zeros((T, 1)) for name in ARRAYS}
    arrays.update(t=np.arange(T) * dt, J_hat=np.zeros(T), step_time=np.zeros(T), e1=norm[:, None])
    return Result(**arrays, meta={"dt": dt})


def test_band_and_hold_are_parameters():
    #            0    0.1  0.2   0.3   0.4   0.5   0.6   0.7   0.8   0.9 s
    r = _result(np.array([0.5, 0.2, 0.06, 0.04, 0.03, 0.021, 0.01, 0.01, 0.01, 0.01]))
    assert metrics.SETTLE_BAND == 5e-2
    assert metrics.settle_time(r) == pytest.approx(0.3)  # default band 5e-2
    assert metrics.settle_time(r, band=2e-2) == pytest.approx(0.6)
    assert metrics.settle_time(r, band=1.0) == 0.0  # inside from the start
    assert math.isnan(metrics.settle_time(r, band=5e-3))  # never inside
    assert metrics.settle_time(r, band=2e-2, hold=0.3) == pytest.approx(0.6)
    assert math.isnan(metrics.settle_time(r, band=2e-2, hold=0.5))  # inside 0.3 s only
    assert metrics.summary(r)["settle_time"] == pytest.approx(0.3)
    assert metrics.summary(r, settle_band=2e-2)["settle_time"] == pytest.approx(0.6)


@pytest.mark.parametrize(
    "kw", [{"band": 0.0}, {"band": -1.0}, {"band": math.nan}, {"band": "0.05"}, {"hold": -1.0}]
)
def test_bad_band_or_hold_is_a_parameter_error(kw):
    r = _result(np.array([0.5, 0.01, 0.01]))
    with pytest.raises(ParameterError, match="settle_time"):
        metrics.settle_time(r, **kw)


def test_flagship_run_settles_near_Tc():
    """The paper's case: ‖e1‖ enters the 5e-2 band at 4.9 s (Tc = 4.5 s) and stays; the old
    2e-2 band sits below the 2.3e-2 steady-state peak, so it only measured the last ripple."""
    r = Scenario(duration=12.0).run()
    assert 4.8 < metrics.settle_time(r) < 5.1
    assert metrics.ss_max(r) > 2e-2  # why 2e-2 is no settling band for this run
    assert metrics.settle_time(r, band=2e-2) > 9.0
    assert math.isnan(metrics.settle_time(r, band=2e-2, hold=5.0))
