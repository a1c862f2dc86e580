"""Control-step and simulated-step benchmarks (``benchmarks/step.py``, ``ptc-ndof bench``)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ptc_ndof.errors import ParameterError
from ptc_ndof.studies.bench.timing import (
    PAPER_US_PER_STEP,
    checked_block,
    control_block,
    interleaved,
    machine,
    median_of_runs,
    record_inputs,
    rnea_aba_block,
    rnea_block,
)

RIVALS = ("slotine-li", "ctpid", "ptsmc", "ctpd")
"""The other laws whose step is timed beside PTC-RLC's (default parameters, default backend)."""


@dataclass
class StepBench:
    """One robot's timings (µs) and ratios; medians over interleaved blocks.

    ``<law>_over_rnea`` is a law's ``step_unchecked`` over one ``pin.rnea`` (the rivals of
    :data:`RIVALS` with ``-`` written ``_``); ``public_over_unchecked`` is PTC-RLC's checked
    ``Controller.step`` over its ``step_unchecked``, both replaying the same inputs from a
    ``reset()``.
    """

    robot: str
    n: int
    controller_us: float
    rnea_us: float
    controller_over_rnea: float
    sim_step_us: float
    rnea_aba_us: float
    sim_over_rnea_aba: float
    numpy_us: float
    numpy_over_rnea: float
    ntsmc_us: float
    ntsmc_over_rnea: float
    baseline_us: float
    baseline_over_rnea: float
    slotine_li_us: float = math.nan
    slotine_li_over_rnea: float = math.nan
    ctpid_us: float = math.nan
    ctpid_over_rnea: float = math.nan
    ptsmc_us: float = math.nan
    ptsmc_over_rnea: float = math.nan
    ctpd_us: float = math.nan
    ctpd_over_rnea: float = math.nan
    public_us: float = math.nan
    public_over_unchecked: float = math.nan


def _field(name: str) -> str:
    return name.replace("-", "_")


def bench_robot(
    robot_spec: str, *, rounds: int = 30, sim_seconds: float = 2.0, numpy_rounds: int = 5
) -> StepBench:
    """Control-step and simulated-step timings of ``robot_spec`` (ptc-rlc, numba backend),
    the rivals' steps and PTC-RLC's checked step, all in one interleaved run.

    Args:
        robot_spec: any spec :func:`ptc_ndof.load_robot` accepts.
        rounds: interleaved blocks per function (each block replays 200 recorded inputs).
        sim_seconds: simulated time of each timed closed-loop run (dt = 1 ms).
        numpy_rounds: blocks for the (slow) numpy reference.
    """
    from ptc_ndof.controllers import make_controller
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.simulation.loop import simulate

    built, inputs = record_inputs(robot_spec)
    nominal, model = built.nominal, built.nominal.model
    params = {"dt": 1e-3, "Tc": 4.5}
    fast = make_controller("ptc-rlc", nominal, **params)
    baseline = make_controller("baseline", nominal, **params)
    ntsmc = make_controller("ntsmc", nominal)
    reference = make_controller("ptc-rlc", nominal, backend="numpy", **params)
    rnea = rnea_block(model, inputs)
    blocks = {
        "ptc": control_block(fast, inputs),
        "rnea": rnea,
        "baseline": control_block(baseline, inputs),
        "ntsmc": control_block(ntsmc, inputs),
    }
    for name in RIVALS:
        blocks[name] = control_block(make_controller(name, nominal), inputs)
    steps = interleaved(blocks, rounds)
    # the checked step against the law alone, back to back (each from a reset()): among the
    # blocks above the law's code would stay warm from the "ptc" block and the checked
    # kernels' would not
    checked = interleaved(
        {
            "public": checked_block(make_controller("ptc-rlc", nominal, **params), inputs),
            "unchecked": control_block(make_controller("ptc-rlc", nominal, **params), inputs, True),
        },
        rounds,
    )
    ref = interleaved({"numpy": control_block(reference, inputs), "rnea": rnea}, numpy_rounds)

    # full loop: simulate() over sim_seconds next to blocks of rnea + aba on the same inputs
    sim_built = Scenario(robot=robot_spec, duration=sim_seconds).build(built.robot)
    sim_steps = round(sim_seconds / 1e-3)

    def sim_block() -> int:
        simulate(
            sim_built.controller,
            sim_built.plant,
            sim_built.reference,
            duration=sim_seconds,
            q0=sim_built.q0,
            v0=sim_built.v0,
        )
        return sim_steps

    rnea_aba = rnea_aba_block(model, inputs * max(1, sim_steps // len(inputs)))
    sim = interleaved({"sim": sim_block, "rnea_aba": rnea_aba}, max(3, rounds // 5))
    med = np.median
    rivals: dict[str, float] = {}
    for name in RIVALS:
        rivals[f"{_field(name)}_us"] = float(med(steps[name]))
        rivals[f"{_field(name)}_over_rnea"] = float(med(steps[name] / steps["rnea"]))
    return StepBench(
        robot=robot_spec,
        n=model.nv,
        controller_us=float(med(steps["ptc"])),
        rnea_us=float(med(steps["rnea"])),
        controller_over_rnea=float(med(steps["ptc"] / steps["rnea"])),
        sim_step_us=float(med(sim["sim"])),
        rnea_aba_us=float(med(sim["rnea_aba"])),
        sim_over_rnea_aba=float(med(sim["sim"] / sim["rnea_aba"])),
        numpy_us=float(med(ref["numpy"])),
        numpy_over_rnea=float(med(ref["numpy"] / ref["rnea"])),
        ntsmc_us=float(med(steps["ntsmc"])),
        ntsmc_over_rnea=float(med(steps["ntsmc"] / steps["rnea"])),
        baseline_us=float(med(steps["baseline"])),
        baseline_over_rnea=float(med(steps["baseline"] / steps["rnea"])),
        public_us=float(med(checked["public"])),
        public_over_unchecked=float(med(checked["public"] / checked["unchecked"])),
        **rivals,
    )


def long_run(robot_spec: str = "panda", duration: float = 50.0, repeats: int = 3) -> dict[str, Any]:
    """Wall time of ``simulate`` for a ``duration`` s run (default: 50 s Panda, 50 000 steps),
    build excluded; median of ``repeats`` runs (and the build time of the first)."""
    from ptc_ndof.model.loading import load_robot
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.simulation.loop import simulate

    robot = load_robot(robot_spec)
    walls, cpus, build = [], [], 0.0
    for i in range(repeats):
        start = time.perf_counter()
        built = Scenario(robot=robot_spec, duration=duration).build(robot)
        if i == 0:
            build = time.perf_counter() - start
        start, start_cpu = time.perf_counter(), time.thread_time()
        result = simulate(
            built.controller,
            built.plant,
            built.reference,
            duration=duration,
            q0=built.q0,
            v0=built.v0,
        )
        walls.append(time.perf_counter() - start)
        cpus.append(time.thread_time() - start_cpu)
    return {
        "robot": robot_spec,
        "duration_s": duration,
        "steps": int(result.t.size),
        "wall_s": float(np.median(walls)),
        "walls_s": walls,
        "cpu_s": float(np.median(cpus)),
        "cpus_s": cpus,
        "build_s": build,
        "status": result.meta["status"],
    }


_COMPILE_PROBE = """
import json, time
t0 = time.perf_counter()
from ptc_ndof.controllers import kernels
from ptc_ndof.simulation import warmup
import numpy as np
t_import = time.perf_counter() - t0
t0 = time.perf_counter()
warmup.warm_up_all()
t_first = time.perf_counter() - t0
hits = sum(sum(d.stats.cache_hits.values()) for d in warmup.dispatchers())
misses = sum(sum(d.stats.cache_misses.values()) for d in warmup.dispatchers())
print(json.dumps({"import_s": t_import, "first_call_s": t_first, "cache_hits": hits,
                  "cache_misses": misses}))
"""


def compile_cost() -> dict[str, Any]:
    """First-call cost of every kernel in two fresh processes sharing an empty cache dir.

    The first process compiles (cache misses) and writes the cache; the second must load it
    (cache hits, no misses): numba's ``cache=True`` works across runs.
    """
    with tempfile.TemporaryDirectory(prefix="ptc_numba_cache_") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        runs = []
        for _ in range(2):
            out = subprocess.run(
                [sys.executable, "-c", _COMPILE_PROBE],
                env=env,
                check=True,
                capture_output=True,
                text=True,
            ).stdout
            runs.append(json.loads(out.strip().splitlines()[-1]))
    return {
        "compile": runs[0],
        "cached": runs[1],
        "second_process_recompiled": runs[1]["cache_misses"] > 0,
    }


def step_report(
    robots: Sequence[str] = ("two-link", "panda", "chain:16"),
    *,
    rounds: int = 30,
    long: bool = True,
    compile: bool = True,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Everything ``benchmarks/step.py`` prints, as one JSON-able dict."""
    report: dict[str, Any] = {"machine": machine(), "robots": []}
    for spec in robots:
        if progress is not None:
            progress(spec)
        report["robots"].append(asdict(bench_robot(spec, rounds=rounds)))
    if long:
        if progress is not None:
            progress("50 s panda run")
        report["panda_50s"] = long_run("panda", 50.0)
    if compile:
        if progress is not None:
            progress("compile cost")
        report["compile"] = compile_cost()
    report["paper_us_per_step"] = PAPER_US_PER_STEP
    return report


def format_step_report(report: dict[str, Any]) -> str:
    """A plain-text table of :func:`step_report`."""
    head = (
        f"{'robot':<10} {'n':>3} {'ctrl µs':>8} {'rnea µs':>8} {'ctrl/rnea':>9} "
        f"{'sim µs':>8} {'rnea+aba':>8} {'sim/(r+a)':>9} {'numpy µs':>9} {'ntsmc/rnea':>10}"
    )
    lines = [head, "-" * len(head)]
    for r in report["robots"]:
        lines.append(
            f"{r['robot']:<10} {r['n']:>3} {r['controller_us']:>8.2f} {r['rnea_us']:>8.2f} "
            f"{r['controller_over_rnea']:>9.2f} {r['sim_step_us']:>8.2f} "
            f"{r['rnea_aba_us']:>8.2f} {r['sim_over_rnea_aba']:>9.2f} {r['numpy_us']:>9.1f} "
            f"{r['ntsmc_over_rnea']:>10.2f}"
        )
    lines.append("")
    lines.extend(format_rivals(report["robots"]))
    if "panda_50s" in report:
        p = report["panda_50s"]
        lines.append(
            f"50 s Panda simulation ({p['steps']} steps): {p['wall_s']:.3f} s wall, "
            f"{p['cpu_s']:.3f} s CPU (median of {len(p['walls_s'])}; build "
            f"{p['build_s']:.2f} s)"
        )
    if "compile" in report:
        c = report["compile"]
        lines.append(
            f"first call, empty cache: {c['compile']['first_call_s']:.2f} s "
            f"({c['compile']['cache_misses']} compilations); second process: "
            f"{c['cached']['first_call_s']:.3f} s ({c['cached']['cache_hits']} cache "
            f"hits, {c['cached']['cache_misses']} misses)"
        )
    m = report["machine"]
    lines.append(f"machine: {m['cpu']}, {m['nproc']} cores, load {m['load_average']}")
    return "\n".join(lines)


def format_rivals(robots: Sequence[dict[str, Any]]) -> list[str]:
    """The step of every law in RNEAs (one ``pin.rnea`` timed beside it) and PTC-RLC's
    checked ``step`` over its ``step_unchecked``."""
    names = ("ptc-rlc", "ntsmc", *RIVALS)
    head = f"{'step / rnea':<10} " + " ".join(f"{n:>10}" for n in names) + f" {'public/law':>10}"
    lines = [head, "-" * len(head)]
    for r in robots:
        cells = [r["controller_over_rnea"], r["ntsmc_over_rnea"]]
        cells += [r.get(f"{_field(n)}_over_rnea", math.nan) for n in RIVALS]
        public = r.get("public_over_unchecked", math.nan)
        lines.append(
            f"{r['robot']:<10} " + " ".join(f"{c:>10.2f}" for c in cells) + f" {public:>10.3f}"
        )
    return lines


def add_step_arguments(parser: Any) -> None:
    """The options of ``benchmarks/step.py`` and ``ptc-ndof bench``."""
    parser.add_argument(
        "--robots", default="two-link,panda,chain:16", help="comma-separated robot specs"
    )
    parser.add_argument(
        "--repeats", type=int, default=3, help="repeat the whole measurement; report the medians"
    )
    parser.add_argument("--rounds", type=int, default=30, help="interleaved blocks per timing")
    parser.add_argument("--no-long", action="store_true", help="skip the 50 s Panda run")
    parser.add_argument(
        "--no-compile",
        action="store_true",
        help="skip the compile-cost probe (two fresh processes)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def step_report_from_args(
    args: Any, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """:func:`step_report` ``args.repeats`` times; medians over the repeats."""
    if args.repeats < 1 or args.rounds < 1:
        raise ParameterError("--repeats and --rounds must be ≥ 1")
    robots = [r.strip() for r in args.robots.split(",") if r.strip()]
    runs = []
    for i in range(args.repeats):
        if progress is not None:
            progress(f"repeat {i + 1}/{args.repeats}")
        runs.append(
            step_report(robots, rounds=args.rounds, long=False, compile=False, progress=progress)
        )
    report: dict[str, Any] = {
        "machine": machine(),
        "robots": [median_of_runs([run["robots"][j] for run in runs]) for j in range(len(robots))],
        "repeats": args.repeats,
        "method": "medians over repeats of per-run medians over interleaved blocks; "
        "µs are thread CPU time per call",
        "runs": [run["robots"] for run in runs],
        "paper_us_per_step": PAPER_US_PER_STEP,
    }
    if not args.no_long:
        if progress is not None:
            progress("50 s panda run")
        report["panda_50s"] = long_run("panda", 50.0, repeats=max(3, args.repeats))
    if not args.no_compile:
        if progress is not None:
            progress("compile cost")
        report["compile"] = compile_cost()
    return report
