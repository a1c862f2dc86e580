"""The paper's figure suite (Figures 3–10) for our implementation: which runs, which plots.

:func:`figure_plan` lists the runs (as :class:`~ptc_ndof.scenario.Scenario` objects) and the
figures drawn from them for one robot; :func:`generate` runs them (a progress bar across runs
on a terminal) and writes the PNG files through :mod:`ptc_ndof.viz.plots`.

The runs, on the robot's ``sine`` reference unless said otherwise:

- PTC-RLC, Baseline (PTC-RLC with the Actor off) and NTSMC: Figures 3–6, each with the
  robot's default gains (Table 1 on the paper's case, :func:`ptc_ndof.design.gains.default_gains`
  elsewhere). On arms other than the paper's two-link case (``robot.case.paper_case``) a
  Baseline with k = 40 is added: roughly the gain the Baseline needs to come near PTC-RLC's
  accuracy without learning.
- PTC-RLC on the ``high-frequency`` and ``step`` references (plus NTSMC on high-frequency,
  to check the paper's statement that it does worse there): Figures 7–9.
- PTC-RLC with Tc ∈ {1, 1.5, 2} s over the first :data:`TC_SWEEP_DURATION` seconds: Figure 10.

Library code: nothing here prints; the ``ptc-ndof figures`` command reports.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ptc_ndof.errors import SimulationDiverged
from ptc_ndof.model import case_for
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.metrics import overshoot, ss_rms
from ptc_ndof.simulation.result import Result
from ptc_ndof.support.progress import progress_bar
from ptc_ndof.support.validation import positive_scalar
from ptc_ndof.viz.parts import robot_title

TC_SWEEP = (1.0, 1.5, 2.0)
"""s, the predefined times of Figure 10."""
TC_SWEEP_DURATION = 10.0
"""s, simulated time of the Tc-sweep runs (the deadlines all fall in the first 2 s)."""
NDOF_BASELINE_K = 40.0
"""Robust gain of the extra Baseline on arms other than the two-link."""
FIGURE_ROBOTS = ("two-link", "panda")
"""The robots of the full figure set (``ptc-ndof figures --all``): the paper's arm and a 7-DOF."""

Draw = Callable[[dict[str, Result], Path, int], Any]


@dataclass(frozen=True)
class FigureSpec:
    """One figure: its file name, what it shows, the runs it needs and how to draw it.

    Attributes:
        name: File stem, e.g. ``fig_two-link_05_error_norm``.
        caption: One sentence on what the figure shows.
        runs: Keys (into :attr:`FigurePlan.runs`) of the runs drawn.
        draw: ``draw(results, path, dpi)`` writes the figure; ``results`` maps run keys to
            Results.
    """

    name: str
    caption: str
    runs: tuple[str, ...]
    draw: Draw


@dataclass(frozen=True)
class FigurePlan:
    """The runs and figures for one robot.

    Attributes:
        robot: Robot spec.
        runs: {run key: Scenario}; keys double as legend labels.
        figures: The figures, in paper order.
    """

    robot: str
    runs: dict[str, Scenario]
    figures: tuple[FigureSpec, ...]


@dataclass
class FigureReport:
    """What :func:`generate` did.

    Attributes:
        paths: The figure files written.
        results: {run key: Result} of every run made (partial ones included).
        plans: The plans that were executed.
        interrupted: Ctrl-C stopped the runs; only figures whose runs all exist were drawn.
        skipped: Names of the figures not drawn (because of an interruption).
    """

    paths: list[Path] = field(default_factory=list)
    results: dict[str, Result] = field(default_factory=dict)
    plans: list[FigurePlan] = field(default_factory=list)
    interrupted: bool = False
    skipped: list[str] = field(default_factory=list)


def robot_slug(robot: str) -> str:
    """File-name-safe short name of a robot spec ("chain:6" → "chain6", a path → its stem)."""
    text = Path(robot).stem if robot.endswith(".urdf") else robot
    return re.sub(r"[^A-Za-z0-9_-]+", "", text) or "robot"


def figure_plan(
    robot: str = Scenario.robot,
    *,
    duration: float = Scenario.duration,
    dt: float = Scenario.dt,
    Tc: float = Scenario.Tc,
) -> FigurePlan:
    """The runs and figures reproducing the paper's Figures 3–10 on ``robot``.

    Args:
        robot: Robot spec (see :func:`ptc_ndof.load_robot`).
        duration: s, simulated time of every run except the Tc sweep (capped at
            :data:`TC_SWEEP_DURATION`).
        dt: s, control period.
        Tc: s, predefined time of the comparison runs.

    Raises:
        ParameterError: ``duration`` or ``dt`` is not a positive number.
    """
    for name, value in (("duration", duration), ("dt", dt), ("Tc", Tc)):
        positive_scalar(name, value, "s")
    from ptc_ndof.viz import plots

    paper = case_for(robot).paper_case
    base = Scenario(robot=robot, duration=duration, dt=dt, Tc=Tc)
    ptc_label = "PTC-RLC"
    compare = {
        ptc_label: base.with_params(controller="ptc-rlc"),
        "Baseline": base.with_params(controller="baseline"),
    }
    if not paper:
        compare[f"Baseline (k = {NDOF_BASELINE_K:g})"] = base.with_params(
            controller="baseline", k=NDOF_BASELINE_K
        )
    compare["NTSMC"] = base.with_params(controller="ntsmc")
    extreme = {
        "high-frequency · PTC-RLC": compare[ptc_label].with_params(reference="high-frequency"),
        "step · PTC-RLC": compare[ptc_label].with_params(reference="step"),
    }
    hf_ntsmc = {"high-frequency · NTSMC": compare["NTSMC"].with_params(reference="high-frequency")}
    sweep_duration = min(duration, TC_SWEEP_DURATION)
    sweep = {
        f"Tc = {tc:g} s": compare[ptc_label].with_params(Tc=tc, duration=sweep_duration)
        for tc in TC_SWEEP
    }
    runs = {**compare, **extreme, **hf_ntsmc, **sweep}
    c, e, s = tuple(compare), tuple(extreme), tuple(sweep)
    where = "" if paper else f" ({robot_title(robot)})"
    prefix = f"fig_{robot_slug(robot)}_"

    def pick(keys: tuple[str, ...], results: dict[str, Result]) -> dict[str, Result]:
        return {k: results[k] for k in keys}

    def joint(results: dict[str, Result], keys: tuple[str, ...], j: int) -> str:
        return plots.joint_name(results[keys[0]], j)  # the URDF's name of joint j

    def extreme_labels(results: dict[str, Result]) -> dict[str, Result]:
        out = {}
        for key in e:
            res = results[key]
            extra = (
                f"overshoot {overshoot(res):.2g} rad"
                if "step" in key
                else f"RMS ‖e1‖ after 10 s {ss_rms(res):.2g} rad"
            )
            out[f"{key}: {extra}"] = res
        return out

    figures = [
        FigureSpec(
            f"{prefix}03_tracking_joint1",
            "Fig. 3: joint 1 tracking (angle and error) of the three controllers.",
            c,
            lambda r, p, d: plots.plot_tracking(
                pick(c, r),
                0,
                p,
                dpi=d,
                title=(f"Fig. 3{where}: tracking of {joint(r, c, 0)}, sine reference"),
            ),
        ),
        FigureSpec(
            f"{prefix}04_tracking_joint2",
            "Fig. 4: joint 2 tracking (angle and error) of the three controllers.",
            c,
            lambda r, p, d: plots.plot_tracking(
                pick(c, r),
                1,
                p,
                dpi=d,
                title=(f"Fig. 4{where}: tracking of {joint(r, c, 1)}, sine reference"),
            ),
        ),
        FigureSpec(
            f"{prefix}05_error_norm",
            "Fig. 5: ‖e1‖ on a log axis with Tc marked.",
            c,
            lambda r, p, d: plots.plot_error_norm(
                pick(c, r), p, dpi=d, title=(f"Fig. 5{where}: tracking error norm, sine reference")
            ),
        ),
        FigureSpec(
            f"{prefix}06_torques",
            "Fig. 6: torques over the run and a zoom on the last 0.3 s.",
            c,
            lambda r, p, d: plots.plot_torques(
                pick(c, r), p, dpi=d, title=(f"Fig. 6{where}: control torques, sine reference")
            ),
        ),
        FigureSpec(
            f"{prefix}07_extreme_error_joint1",
            "Fig. 7: joint 1 error of PTC-RLC on the high-frequency and step references.",
            e,
            lambda r, p, d: plots.plot_joint_error(
                extreme_labels(r),
                0,
                p,
                dpi=d,
                title=(
                    f"Fig. 7{where}: error of {joint(r, e, 0)}, high-frequency and step references"
                ),
            ),
        ),
        FigureSpec(
            f"{prefix}08_extreme_error_norm",
            "Fig. 8: ‖e1‖ (log) on the high-frequency and step references, with "
            "NTSMC on high-frequency for comparison.",
            (*e, *hf_ntsmc),
            lambda r, p, d: plots.plot_error_norm(
                pick((*e, *hf_ntsmc), r),
                p,
                dpi=d,
                title=(f"Fig. 8{where}: error norm, high-frequency and step references"),
            ),
        ),
        FigureSpec(
            f"{prefix}09_extreme_torque_joint1",
            "Fig. 9: joint 1 torque of PTC-RLC on the high-frequency and step "
            "references, with a zoom on the start-up peak.",
            e,
            lambda r, p, d: plots.plot_torques(
                pick(e, r),
                p,
                joints=[0],
                dpi=d,
                zoom=(0.0, min(1.5, duration)),
                clip_percentile=None,
                title=f"Fig. 9{where}: PTC-RLC torque, high-frequency and step references",
            ),
        ),
        FigureSpec(
            f"{prefix}10_tc_sweep",
            "Fig. 10: joint 1 error and ‖e1‖ for Tc = 1, 1.5, 2 s, deadlines dotted.",
            s,
            lambda r, p, d: plots.plot_tc_sweep(
                {runs[k].Tc: r[k] for k in s},
                0,
                p,
                dpi=d,
                title=(
                    f"Fig. 10{where}: predefined time Tc = 1, 1.5, 2 s, error of "
                    f"{joint(r, s, 0)} (dotted: deadlines)"
                ),
            ),
        ),
    ]
    return FigurePlan(robot=robot, runs=runs, figures=tuple(figures))


def run_plan(
    plan: FigurePlan, *, progress: bool | None = None, results: dict[str, Result] | None = None
) -> tuple[dict[str, Result], bool]:
    """Run every scenario of ``plan`` not already in ``results``.

    A diverged run keeps its partial Result (status "diverged"). Ctrl-C stops the current
    run (its partial Result is kept, status "interrupted") and skips the rest.

    Args:
        plan: The plan.
        progress: Progress bar across runs (and within each run): True, False or None (only
            on an interactive terminal).
        results: Results to reuse and extend.

    Returns:
        ({run key: Result}, interrupted).
    """
    results = {} if results is None else results
    todo = [k for k in plan.runs if k not in results]
    bar = progress_bar(len(todo), progress, desc=plan.robot)
    interrupted = False
    try:
        for key in todo:
            if bar is not None:
                bar.set_postfix_str(key)
            try:
                res = plan.runs[key].run(progress=progress)
            except SimulationDiverged as exc:
                if exc.result is None:
                    raise
                res = exc.result
            except KeyboardInterrupt:
                interrupted = True
                break
            results[key] = res
            if bar is not None:
                bar.update(1)
            if res.meta.get("status") == "interrupted":
                interrupted = True
                break
    finally:
        if bar is not None:
            bar.close()
    return results, interrupted


def generate(
    out: str | Path,
    *,
    robots: tuple[str, ...] = FIGURE_ROBOTS[:1],
    duration: float = Scenario.duration,
    dt: float = Scenario.dt,
    progress: bool | None = None,
    dpi: int | None = None,
) -> FigureReport:
    """Run the plans of ``robots`` and write their figures as PNG files into ``out``.

    Args:
        out: Output directory (created).
        robots: Robot specs, e.g. ("two-link", "panda").
        duration: s, simulated time of each run (the Tc sweep is capped at 10 s).
        dt: s, control period.
        progress: Progress bars: True, False or None (only on an interactive terminal).
        dpi: Resolution of the PNG files (default :data:`ptc_ndof.viz.plots.DPI`).

    Returns:
        A :class:`FigureReport`; after Ctrl-C, ``interrupted`` is set and the figures whose
        runs were all made are still written.
    """
    from ptc_ndof.viz import plots

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    report = FigureReport()
    for robot in robots:
        plan = figure_plan(robot, duration=duration, dt=dt)
        report.plans.append(plan)
        results: dict[str, Result] = {}
        if not report.interrupted:
            results, report.interrupted = run_plan(plan, progress=progress)
        report.results.update({f"{robot}: {k}": v for k, v in results.items()})
        for spec in plan.figures:
            complete = all(
                k in results and results[k].meta.get("status") != "interrupted" for k in spec.runs
            )
            if not complete:
                report.skipped.append(spec.name)
                continue
            path = out / f"{spec.name}.png"
            spec.draw(results, path, plots.DPI if dpi is None else dpi)
            report.paths.append(path)
    return report
