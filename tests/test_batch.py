"""ptc_ndof.run_batch: many variants of one world in lockstep, each equal to its single run."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof import Scenario
from ptc_ndof.errors import ParameterError, SimulationDiverged
from ptc_ndof.simulation.loop import DivergenceGuard

CONTROLLERS = ("ptc-rlc", "baseline", "ntsmc", "ctpd", "ctpid", "slotine-li", "ptsmc")


def _single(scenario: Scenario, variant: dict) -> Scenario:
    """The scenario a variant stands for, built the way a user would write it."""
    direct = {k: v for k, v in variant.items() if k not in ("controller_params", "plant")}
    out = dataclasses.replace(scenario, **direct)
    if "controller_params" in variant:
        out = out.with_params(**variant["controller_params"])
    if "plant" in variant:
        out = dataclasses.replace(out, plant={**(scenario.plant or {}), **variant["plant"]})
    return out


def _assert_same_summary(single: dict, batched: dict) -> None:
    for key, a in single.items():
        b = batched[key]
        if key == "us_per_step":  # a timing, not a result
            continue
        if isinstance(a, float) and math.isnan(a):
            assert math.isnan(b), key
            continue
        assert b == pytest.approx(a, rel=1e-9, abs=1e-13), key


def _check(scenario: Scenario, variants: list[dict], *, keep: str = "metrics") -> None:
    batch = ptc_ndof.run_batch(scenario, variants, keep=keep)
    assert len(batch) == len(variants) and batch.status == ["complete"] * len(variants)
    for i, variant in enumerate(variants):
        result = _single(scenario, variant).run()
        _assert_same_summary(ptc_ndof.metrics.summary(result), batch.summaries[i])
        if keep == "all":
            kept = batch.result(i)  # abaInParallel's WORLD-frame ABA: equal to round-off
            for field in ("q", "tau", "e1"):
                a, b = getattr(kept, field), getattr(result, field)
                scale = np.maximum(1.0, np.max(np.abs(b), axis=0))
                assert np.max(np.abs(a - b) / scale) < 1e-9, field
            assert kept.meta["params"] == result.meta["params"]


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_every_controller_equals_its_single_runs(controller: str) -> None:
    scenario = Scenario(controller=controller, duration=3.0)
    variants = [{}, {"seed": 4}, {"plant": {"amplitude": 1.0}}]
    if Scenario(controller=controller).build().controller.takes_Tc:
        variants.append({"Tc": 2.0})  # another delay-buffer length in the same batch
    _check(scenario, variants)


@pytest.mark.parametrize("controller", ["ptc-rlc", "slotine-li"])
def test_panda_variants_equal_their_single_runs_with_logs(controller: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _check(
            Scenario(robot="panda", controller=controller, duration=1.5),
            [{}, {"controller_params": {"k": 12.0}} if controller == "ptc-rlc" else {"seed": 1}],
            keep="all",
        )


def test_gain_variants_use_the_compiled_batch_path() -> None:
    batch = ptc_ndof.run_batch(
        Scenario(duration=1.0), [{"controller_params": {"k": k}} for k in (10.0, 20.0, 30.0)]
    )
    assert (batch.meta["laws"], batch.meta["plant"]) == ("compiled", "compiled")
    ss = [s["ss_rms"] for s in batch.summaries]
    assert len(set(ss)) == 3  # three different runs, not one copied


def test_mujoco_engine_equals_its_single_runs() -> None:
    pytest.importorskip("mujoco")
    scenario = Scenario(duration=2.0, plant={"engine": "mujoco"})
    _check(scenario, [{}, {"plant": {"damping": 0.3}}, {"controller_params": {"k": 15.0}}])


def test_sensors_delay_and_rk4_plants_equal_their_single_runs() -> None:
    _check(
        Scenario(duration=2.0, plant={"noise_q": 1e-3, "delay_steps": 2}),
        [{}, {"seed": 7}, {"plant": {"integrator": "rk4"}}],
        keep="all",
    )


def test_log_every_and_initial_state_variants() -> None:
    _check(Scenario(duration=2.0, log_every=7), [{}, {"q0": (0.2, -0.3)}, {"v0": (0.1, 0.0)}])


def test_a_diverging_variant_stops_and_the_others_go_on() -> None:
    guard = DivergenceGuard(max_error=0.6)
    scenario = Scenario(duration=2.0)
    far = {"q0": (2.0, 2.0)}  # |e1| > 0.6 rad at once
    batch = ptc_ndof.run_batch(scenario, [{}, far, {"seed": 1}], guard=guard)
    assert batch.status == ["complete", "diverged", "complete"]
    assert math.isnan(batch.summaries[1]["ss_rms"]) and "e1 of joint" in batch.errors[1]
    with pytest.raises(SimulationDiverged) as single:
        _single(scenario, far).run(guard=guard)
    assert batch.t_end[1] == pytest.approx(single.value.t)
    _assert_same_summary(ptc_ndof.metrics.summary(scenario.run(guard=guard)), batch.summaries[0])


@pytest.mark.parametrize(
    ("variants", "words"),
    [
        ([{"robot": "panda"}], "cannot vary"),
        ([{"dt": 1e-4}], "cannot vary"),
        ([{"controller": "ctpd"}], "cannot vary"),
        ([{"plant": {"engine": "mujoco"}}], "change the world"),
        ([["k", 1]], "must be a dict"),
        ({"controller_params": {"k": 1}}, "list of dicts"),
        ([], "at least one variant"),
        ([{"controller_params": 3}], "controller_params must be a dict"),
    ],
)
def test_variants_that_change_the_world_are_refused(variants: object, words: str) -> None:
    with pytest.raises(ParameterError, match=words):
        ptc_ndof.run_batch(Scenario(duration=0.5), variants)  # type: ignore[arg-type]


def test_bad_keep_and_metrics_only_results() -> None:
    with pytest.raises(ParameterError, match="keep"):
        ptc_ndof.run_batch(Scenario(duration=0.2), [{}], keep="everything")
    batch = Scenario(duration=0.2).run_batch([{}])
    with pytest.raises(ParameterError, match="keep='all'"):
        batch.result(0)


def test_batch_table_has_a_row_per_variant() -> None:
    pytest.importorskip("pandas")
    batch = ptc_ndof.run_batch(
        Scenario(duration=0.5), [{"controller_params": {"k": 9.0}}, {"plant": {"viscous": 0.1}}]
    )
    frame = batch.to_pandas()
    assert list(frame["variant"]) == [0, 1] and frame.loc[0, "k"] == 9.0
    assert frame.loc[1, "plant.viscous"] == 0.1 and "ss_rms" in frame.columns


def test_the_world_is_built_once_and_robots_are_copies() -> None:
    first = ptc_ndof.load_robot("panda")
    second = ptc_ndof.load_robot("panda")
    assert first.model is not second.model
    second.model.inertias[1].mass = 99.0  # changing one caller's robot ...
    assert ptc_ndof.load_robot("panda").model.inertias[1].mass != 99.0  # ... leaves the rest
    assert first.model.inertias[1].mass != 99.0


def test_a_variant_off_the_compiled_path_leaves_the_others_on_it() -> None:
    variants = [{}, {"plant": {"noise_q": 1e-3}, "seed": 2}, {"controller_params": {"k": 15.0}}]
    batch = ptc_ndof.run_batch(Scenario(duration=1.5), variants)
    assert batch.meta["groups"] == 2 and batch.meta["plant"] == "compiled+per-variant"
    _check(Scenario(duration=1.5), variants)
