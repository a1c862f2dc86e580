"""The batched engine against its physics floor, and the many-run workloads it serves.

Measured in one process (``ptc-ndof bench --batch``), wall clock (Pinocchio's batched calls
run on several threads, which a thread CPU clock would not count), in interleaved rounds:

- the batched state-step: :func:`ptc_ndof.run_batch` of B gain variants of a Panda scenario,
  wall time / (B × steps), µs;
- its floor: one ``pin.rneaInParallel`` (nominal model) plus one ``pin.abaInParallel`` (true
  model) at the same B and threads, per state, µs: the physics alone, with no control law,
  plant forces, metrics or Python loop;
- the ratio of the two, per round (median reported), for each thread count;
- the workloads: a 100-trial ``tune`` of a 10 s Panda scenario (serial backend, with
  ``tune_trials``), the 8-run Panda gain sweep of 20 s runs, and ``Scenario.run()`` of 10 s
  and 50 s Panda runs after a first run in the process (the robot already parsed).
"""

from __future__ import annotations

import statistics
import time
import warnings
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.simulation.world import World


__all__ = ["bench_batch", "format_batch_report"]


def _floor_block(world: World, batch: int, threads: int, steps: int) -> Callable[[], float]:
    """One round of the physics floor: ``steps`` × (rneaInParallel + abaInParallel)."""
    nominal, true = world.nominal.model, world.plant.model
    pools = pin.ModelPool(nominal, batch), pin.ModelPool(true, batch)
    rng = np.random.default_rng(0)
    q = world.q0[None, :] + 0.1 * rng.standard_normal((batch, true.nq))
    v, u = 0.5 * rng.standard_normal((2, batch, true.nv))
    tau, a = np.zeros((batch, true.nv)), np.zeros((batch, true.nv))

    def run() -> float:
        start = time.perf_counter()
        for _ in range(steps):
            pin.rneaInParallel(threads, pools[0], q.T, v.T, u.T, tau.T)
            pin.abaInParallel(threads, pools[1], q.T, v.T, tau.T, a.T)
        return (time.perf_counter() - start) / (steps * batch) * 1e6

    return run


def _batched_block(
    scenario: Scenario, world: World, batch: int, threads: int
) -> Callable[[], float]:
    from ptc_ndof.scenario import run_batch

    variants = [{"controller_params": {"k": 10.0 + 0.2 * i}} for i in range(batch)]

    def run() -> float:
        out = run_batch(scenario, variants, threads=threads, world=world)
        return float(out.meta["us_per_state_step"])

    return run


def _wall(fn: Callable[[], Any]) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def bench_batch(
    robot: str = "panda",
    batch: int = 64,
    threads: Sequence[int] = (1, 2),
    duration: float = 1.0,
    rounds: int = 5,
    tune_trials: int = 0,
    workloads: bool = True,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The report of the module docstring (a JSON-able dict)."""
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.studies.sweep import sweep
    from ptc_ndof.studies.tune import tune

    say = progress or (lambda _step: None)
    scenario = Scenario(robot=robot, duration=duration)
    world = scenario.world()
    steps = round(duration / scenario.dt)
    rows = []
    for th in threads:
        say(f"batch B={batch}, {th} thread(s)")
        batched = _batched_block(scenario, world, batch, th)
        floor = _floor_block(world, batch, th, steps)
        batched(), floor()  # warm: compile / load kernels, first-touch memory
        pairs = [(batched(), floor()) for _ in range(rounds)]
        rows.append(
            {
                "robot": robot,
                "batch": batch,
                "threads": th,
                "state_step_us": statistics.median(p[0] for p in pairs),
                "floor_us": statistics.median(p[1] for p in pairs),
                "over_floor": statistics.median(p[0] / p[1] for p in pairs),
            }
        )
    report: dict[str, Any] = {"batch": rows, "duration": duration, "rounds": rounds}
    if not workloads:
        return report
    say("Scenario.run (after a first run)")
    Scenario(robot="panda", duration=1.0).run()
    report["run_10s_s"] = _wall(lambda: Scenario(robot="panda", duration=10.0).run())
    report["run_50s_s"] = _wall(lambda: Scenario(robot="panda", duration=50.0).run())
    say("8-run Panda sweep, 20 s runs")
    grid = {"k": [10, 12, 14, 16, 18, 20, 22, 24]}
    sweep_base = Scenario(robot="panda", duration=20.0)
    report["sweep8_s"] = _wall(lambda: sweep(sweep_base, grid, backend="serial"))
    if tune_trials:
        say(f"tune, {tune_trials} trials of a 10 s Panda scenario")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            base = Scenario(robot="panda", duration=10.0)
            report["tune_trials"] = tune_trials
            report["tune_s"] = _wall(lambda: tune(base, trials=tune_trials, backend="serial"))
    return report


def format_batch_report(report: dict[str, Any]) -> str:
    """The report as a table (and the workloads' wall times)."""
    lines = [
        f"batched state-step vs its floor (rneaInParallel + abaInParallel per state), "
        f"{report['duration']:g} s runs, median of {report['rounds']} interleaved rounds",
        f"{'robot':10s}{'B':>5s}{'threads':>9s}{'state-step µs':>15s}{'floor µs':>10s}"
        f"{'ratio':>8s}",
    ]
    for r in report["batch"]:
        lines.append(
            f"{r['robot']:10s}{r['batch']:5d}{r['threads']:9d}{r['state_step_us']:15.2f}"
            f"{r['floor_us']:10.2f}{r['over_floor']:8.2f}"
        )
    for key, label in (
        ("run_10s_s", "Scenario(robot='panda', duration=10).run(), after a first run"),
        ("run_50s_s", "Scenario(robot='panda', duration=50).run()"),
        ("sweep8_s", "sweep of 8 gains, Panda, 20 s runs, serial"),
        ("tune_s", f"tune, {report.get('tune_trials')} trials, Panda 10 s, serial"),
    ):
        if key in report:
            lines.append(f"{label:66s} {report[key]:7.2f} s")
    return "\n".join(lines)
