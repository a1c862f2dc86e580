"""design.ranges and tune.space: every class's search follows from the world (the bound δ,
the ratio c, dt); CT-PD and CT-PID search their closed-loop poles and map them back exactly."""

from __future__ import annotations

import numpy as np
import pytest

from ptc_ndof import Scenario
from ptc_ndof.controllers.ctpd import CTPDParams
from ptc_ndof.controllers.ctpid import CTPIDParams
from ptc_ndof.design.bound import acceleration_ratio, uncertainty_bound
from ptc_ndof.design.ranges import ModalPD, ModalPID, search_design
from ptc_ndof.studies.tune.space import search_space


@pytest.fixture(scope="module")
def panda():
    return {
        name: Scenario(robot="panda", controller=name, duration=2.0).build()
        for name in ("ptsmc", "ntsmc", "ctpd", "ctpid", "slotine-li", "ptc-rlc")
    }


@pytest.mark.parametrize(("transform", "params"), [(ModalPD, CTPDParams), (ModalPID, CTPIDParams)])
@pytest.mark.parametrize("c", [1.0, 1.8, 0.6])
def test_poles_map_back_to_the_gains(transform, params, c):
    modal = transform(c)
    defaults = params()
    gains = modal(modal.poles(defaults))
    for name, value in gains.items():
        assert value == pytest.approx(getattr(defaults, name), rel=1e-9), name


def test_ctpid_defaults_put_the_integral_pole_beyond_the_pair():
    poles = ModalPID(1.8).poles(CTPIDParams())
    assert poles["alpha"] == pytest.approx(8.87, abs=0.01)  # s³ + 36 s² + 180 s + 360
    assert poles["omega"] == pytest.approx(3.437, abs=1e-3)


def test_switching_gains_start_above_the_bound(panda):
    world = panda["ptsmc"].world
    delta = float(np.max(uncertainty_bound(world)))
    for name, gain in (("ptsmc", "k"), ("ntsmc", "k2")):
        built = panda[name]
        q = search_design(built.world, built.controller).quantities[gain]
        assert q.low == pytest.approx(delta) and q.high == pytest.approx(20 * delta)
        assert q.start == pytest.approx(1.2 * delta)
    layer = search_design(world, panda["ptsmc"].controller).quantities["boundary_layer"]
    c = acceleration_ratio(world)
    assert layer.start == pytest.approx(c * 1e-3 * 1.2 * delta / 0.5)  # c dt k / φ = 0.5


def test_ctpd_searches_its_poles_and_a_gain_range_searches_gains(panda):
    built = panda["ctpd"]
    space = search_space(built.controller, built.world)
    assert set(space) == {"omega", "zeta"}
    assert (space["omega"].low, space["omega"].high) == pytest.approx((1.0, 100.0))  # 1/(10 dt)
    c = acceleration_ratio(built.world)
    assert space.params({"omega": 20.0, "zeta": 1.0}) == pytest.approx(
        {"kp": 400.0 / c, "kd": 40.0 / c}
    )
    assert space.params(space.start) == pytest.approx({"kp": 100.0, "kd": 20.0})
    assert space.targets == ("kp", "kd")
    direct = search_space(built.controller, built.world, space={"kp": (10.0, 1e4)})
    assert set(direct) == {"kp", "kd"} and direct.transform is None
    assert (direct["kp"].low, direct["kp"].high) == (10.0, 1e4)


def test_the_ptc_start_is_the_designers(panda):
    from ptc_ndof.design.gains import suggest_gains

    built = panda["ptc-rlc"]
    start = search_design(built.world, built.controller).start
    gains = suggest_gains(scenario=built.world)
    assert start["k"] == pytest.approx(float(np.max(gains["k"])))
    assert start["eta_a"] == pytest.approx(float(np.max(gains["eta_a"])))
