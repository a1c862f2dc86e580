"""Ready-made studies on the paper's 2-DOF case: a sweep, a CSV and a figure each.

- ``tc``: the predefined time Tc ∈ {1, 1.5, 2, 4.5} s (the paper's Tc sweep);
- ``mismatch``: nominal masses = 1.0 … 2.5 × the true masses (the paper uses 1.8);
- ``disturbance``: amplitude A of the sinusoidal disturbance, 0 … 8 N·m (the paper: 2).

Each runs PTC-RLC and the Baseline (the same law without the Actor) on the sine reference for
every value and seed, then plots ‖e1(Tc)‖ and the steady-state RMS of ‖e1‖ against the swept
value, mean ± sample standard deviation over seeds as error bars.

Seeds: the paper's plant is deterministic, so the seed varies the initial state
(:func:`seed_initial_state`): seed 0 is the paper's q(0) = [0.5, 0.5], seed s ≥ 1 adds an
offset drawn uniformly in ±``INITIAL_SPREAD`` rad per joint. The spread therefore measures
sensitivity to the initial condition. ``Scenario.seed`` is passed on as well, so stochastic
plant options (sensor noise) are seeded by it when a study's base scenario turns them on.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ptc_ndof.errors import ParameterError, UnknownNameError
from ptc_ndof.model import case_for
from ptc_ndof.scenario import Scenario
from ptc_ndof.studies.sweep import Progress, SweepTable, sweep
from ptc_ndof.support.atomic import atomic_write

INITIAL_SPREAD = 0.1  # rad, half-width of the seeded initial-state offset
PAPER_Q0: tuple[float, ...] = case_for(Scenario().robot).q0 or ()
"""rad, the paper's q(0) = [0.5, 0.5]: the registry's record of the default robot."""
CONTROLLERS = ("ptc-rlc", "baseline")
METRICS = ("e_at_Tc", "ss_rms")  # the two panels of every study figure


def seed_initial_state(scenario: Scenario) -> Scenario:
    """Scenario with q0 offset by a seeded draw: seed 0 unchanged, seed s ≥ 1 moved by
    ``numpy.random.default_rng(s).uniform(-INITIAL_SPREAD, INITIAL_SPREAD, n)`` rad.

    Deterministic in (scenario.q0, scenario.seed), so the runs are reproducible on any backend.

    Raises:
        ParameterError: ``scenario.q0`` is None (the offset needs explicit initial angles).
    """
    if scenario.seed == 0:
        return scenario
    if scenario.q0 is None:
        raise ParameterError(
            "seed_initial_state needs explicit initial angles: set Scenario(q0=...)"
        )
    q0 = np.asarray(scenario.q0, dtype=float)
    offset = np.random.default_rng(scenario.seed).uniform(-INITIAL_SPREAD, INITIAL_SPREAD, q0.size)
    return dataclasses.replace(scenario, q0=tuple((q0 + offset).tolist()))


@dataclass(frozen=True)
class Study:
    """A named one-axis sweep on a base scenario, with how to plot it.

    Attributes:
        name: Key in :data:`STUDIES` (and the file stem study_<name>).
        axis: The swept grid key (see :func:`ptc_ndof.studies.sweep.sweep`).
        values: The swept values.
        label: x-axis label, with unit.
        title: Figure title.
        base: Scenario every run starts from.
        paper_value: The paper's setting of ``axis`` (marked on the figure), or None.
    """

    name: str
    axis: str
    values: tuple[float, ...]
    label: str
    title: str
    base: Scenario
    paper_value: float | None = None


PAPER_CASE = Scenario(q0=PAPER_Q0)

STUDIES: dict[str, Study] = {
    "tc": Study(
        "tc",
        "Tc",
        (1.0, 1.5, 2.0, 4.5),
        "predefined time Tc [s]",
        "Tc sweep (two-link, sine reference)",
        PAPER_CASE,
        4.5,
    ),
    "mismatch": Study(
        "mismatch",
        "nominal_mass_scale",
        (1.0, 1.25, 1.5, 1.8, 2.0, 2.25, 2.5),
        "nominal mass / true mass",
        "Model mismatch (two-link, sine, Tc = 4.5 s)",
        PAPER_CASE,
        1.8,
    ),
    "disturbance": Study(
        "disturbance",
        "plant.amplitude",
        (0.0, 1.0, 2.0, 4.0, 8.0),
        "disturbance amplitude A [N·m]",
        "Disturbance amplitude (two-link, sine, Tc = 4.5 s)",
        PAPER_CASE,
        2.0,
    ),
}

# docs/algorithm.md §8: the numpy prototype's ‖e1(Tc)‖ on the sine case, and the paper's claim.
PROTOTYPE_E_AT_TC = {1.0: 5.3e-2, 1.5: 4.4e-3, 2.0: 5.9e-3, 4.5: 9.6e-2}
PAPER_E_AT_TC1 = 0.05  # rad, ‖e1(Tc)‖ < 0.05 at Tc = 1 s
PAPER_SS = 1e-2  # rad, PTC-RLC steady-state ‖e1‖ below this


class StudyOutput(NamedTuple):
    """What :func:`run_study` produced."""

    study: Study
    table: SweepTable
    csv: Path
    figure: Path


def get_study(name: str) -> Study:
    """The study registered under ``name``, or UnknownNameError listing them."""
    try:
        return STUDIES[name]
    except KeyError:
        raise UnknownNameError(f"unknown study {name!r}; known: {', '.join(STUDIES)}") from None


def run_study(
    name: str,
    out_dir: str | Path,
    *,
    duration: float = 50.0,
    seeds: Iterable[int] = range(3),
    controllers: Sequence[str] = CONTROLLERS,
    values: Sequence[float] | None = None,
    backend: str = "processes",
    n_jobs: int | None = None,
    client: Any = None,
    progress: Progress | None = None,
) -> StudyOutput:
    """Run one study, write ``study_<name>.csv`` and ``study_<name>.png`` into ``out_dir``.

    Args:
        name: "tc", "mismatch" or "disturbance".
        out_dir: Directory for the CSV and the figure (created).
        duration: s, simulated time of each run (the paper: 50).
        seeds: Seeds (see :func:`seed_initial_state`).
        controllers: Controllers compared (default PTC-RLC and Baseline).
        values: Override of the swept values (default: the study's).
        backend, n_jobs, client, progress: As in :func:`ptc_ndof.studies.sweep.sweep`.
    """
    study = get_study(name)
    if values is not None:
        study = dataclasses.replace(study, values=tuple(float(v) for v in values))
    grid = {"controller": list(controllers), study.axis: list(study.values)}
    table = sweep(
        dataclasses.replace(study.base, duration=duration),
        grid,
        seeds=seeds,
        backend=backend,
        n_jobs=n_jobs,
        client=client,
        progress=progress,
        prepare=seed_initial_state,
    )
    out = Path(out_dir)
    csv = table.to_csv(out / f"study_{study.name}.csv")
    figure = plot_study(study, table, out / f"study_{study.name}.png")
    return StudyOutput(study, table, csv, figure)


def plot_study(study: Study, table: SweepTable, path: str | Path) -> Path:
    """Two panels, ‖e1(Tc)‖ and steady-state RMS ‖e1‖ vs the swept value (log y), one line
    per controller, mean ± std over seeds; saved as PNG (matplotlib, no display needed)."""
    from matplotlib.figure import Figure

    from ptc_ndof.viz.palette import controller_colour, controller_label

    fig = Figure(figsize=(9.0, 3.8), layout="constrained")
    axes = fig.subplots(1, 2)
    seeds = len(table.meta.get("seeds", [])) or len({r["seed"] for r in table.rows})
    for ax, metric in zip(axes, METRICS, strict=True):
        for controller in dict.fromkeys(table.column("controller")):
            stats = table.where(controller=controller).aggregate(
                metric, by=[study.axis], frame=False
            )
            x = np.array([s[study.axis] for s in stats], dtype=float)
            mean = np.array([s["mean"] for s in stats])
            std = np.array([s["std"] for s in stats])
            ax.errorbar(
                x,
                mean,
                yerr=_clip_below(mean, std),
                marker="o",
                capsize=3,
                color=controller_colour(controller),
                label=controller_label(controller),
            )
            failed = [s[study.axis] for s in stats if s["failed"]]
            if failed:
                ax.plot(
                    failed,
                    [_axis_floor(mean)] * len(failed),
                    "kx",
                    label=f"{controller_label(controller)}: failed/diverged",
                )
        _annotate(ax, study, metric)
        ax.set_yscale("log")
        ax.set_xlabel(study.label)
        ax.set_ylabel(
            {"e_at_Tc": "‖e1(Tc)‖ [rad]", "ss_rms": "steady-state RMS ‖e1‖ [rad]"}[metric]
        )
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(
        f"{study.title}: {seeds} seed(s), {_duration(table)} s runs, mean ± std over seeds",
        fontsize=10,
    )
    fmt = Path(path).suffix[1:] or "png"
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=120, format=fmt), kind="figure")


def _annotate(ax: Any, study: Study, metric: str) -> None:
    if study.paper_value is not None and study.name != "tc":
        ax.axvline(study.paper_value, color="grey", ls=":", lw=1, label="paper setting")
    if metric == "ss_rms":
        ax.axhline(PAPER_SS, color="black", ls="--", lw=1, label="paper: PTC-RLC < 1e-2")
    elif study.name == "tc":
        x = sorted(PROTOTYPE_E_AT_TC)
        ax.plot(
            x,
            [PROTOTYPE_E_AT_TC[v] for v in x],
            "s",
            mfc="none",
            color="grey",
            label="prototype (docs/algorithm.md §8)",
        )
        ax.hlines(PAPER_E_AT_TC1, 0.8, 1.2, colors="black", lw=2, label="paper: < 0.05 at Tc = 1")


def _clip_below(mean: np.ndarray, std: np.ndarray) -> np.ndarray:
    """Asymmetric error bars that stay above 0 on a log axis."""
    lower = np.where(np.isfinite(mean), np.minimum(std, 0.9 * mean), 0.0)
    return np.vstack([lower, np.nan_to_num(std)])


def _axis_floor(mean: np.ndarray) -> float:
    good = mean[np.isfinite(mean) & (mean > 0)]
    return float(good.min() / 2) if good.size else 1e-3


def _duration(table: SweepTable) -> str:
    ends = [r["t_end"] for r in table.rows if r.get("status") == "complete"]
    return f"{max(ends):g}" if ends else "?"


def summary_lines(output: StudyOutput, fmt: Callable[[float], str] | None = None) -> list[str]:
    """One line per (controller, value): mean ± std of ‖e1(Tc)‖ and ss RMS, failed count."""
    fmt = fmt or (lambda x: "nan" if not math.isfinite(x) else f"{x:.3g}")
    axis = output.study.axis
    lines = []
    for controller in dict.fromkeys(output.table.column("controller")):
        sub = output.table.where(controller=controller)
        e_tc = sub.aggregate("e_at_Tc", by=[axis], frame=False)
        ss = sub.aggregate("ss_rms", by=[axis], frame=False)
        for a, b in zip(e_tc, ss, strict=True):
            note = f"  ({a['failed']} failed)" if a["failed"] else ""
            lines.append(
                f"{controller:<9} {axis} = {a[axis]:<6g} e_at_Tc {fmt(a['mean'])} ± "
                f"{fmt(a['std'])}   ss_rms {fmt(b['mean'])} ± {fmt(b['std'])}{note}"
            )
    return lines
