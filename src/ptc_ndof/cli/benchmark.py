"""``ptc-ndof benchmark``: robots × plants × references × controllers, every controller with its
default gains and with gains tuned alike, one row each, a table (text, Markdown or JSON), the
findings it supports, a CSV/Parquet file and the error-against-smoothness figure;
``--pareto``: the fronts of error against effort instead."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ptc_ndof.cli.common import UNITS, default_of, fmt, guard_args, time_limit_arg
from ptc_ndof.controllers import CONTROLLERS
from ptc_ndof.errors import ParameterError
from ptc_ndof.plant import ENGINES
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.simulation.references import REFERENCES
from ptc_ndof.studies.benchmark import (
    AXES,
    METRIC_COLUMNS,
    HeldOut,
    benchmark,
    benchmark_figure,
    findings,
    save_table,
)
from ptc_ndof.studies.benchmark.pareto import EFFORTS, pareto, pareto_figure, verdicts
from ptc_ndof.studies.sweep.journal import check_table_path
from ptc_ndof.support.atomic import check_writable
from ptc_ndof.support.progress import run_counter
from ptc_ndof.viz.canvas import check_figure_path

_UNITS = {**UNITS, "step_over_rnea": "RNEA"}
_COLUMNS = (*METRIC_COLUMNS, "ss_start")  # and the start of the steady-state window


def _default(name: str) -> str:
    value = default_of(benchmark, name)
    return value if isinstance(value, str) else ",".join(value)


def add_benchmark(sub: Any) -> None:
    p = sub.add_parser(
        "benchmark",
        help="PTC-RLC against the field: robots × plants × controllers, one row each",
        description="Run every robot × plant × reference × controller on the paper's 1.8× "
        "mass mismatch, with each controller's default gains and with gains tuned alike (the "
        "same trials, objective and seed for every law), the tuned gains also on a held-out "
        "condition, and the ablations; print one row per run and the findings. Specs: a "
        "controller NAME[:PARAM=VALUE...] (e.g. ctpd:kp=400), a plant ENGINE[:FIELD=VALUE...] "
        "(e.g. mujoco:damping=0.5:armature=0.01). A run that diverges is a row with its "
        "status, time and joint; the others go on. --pareto tunes every controller at several "
        "effort weights and draws the fronts of error against effort instead.",
    )
    p.add_argument(
        "--robots",
        default=_default("robots"),
        help="comma-separated robot specs (shipped names, example-robot-data names, "
        "chain:N, URDF paths)",
    )
    p.add_argument(
        "--controllers",
        default=_default("controllers"),
        help=f"comma-separated controller specs; names: {', '.join(CONTROLLERS)}",
    )
    p.add_argument(
        "--plants",
        default=_default("plants"),
        help=f"comma-separated plant specs; engines: {', '.join(ENGINES)}",
    )
    p.add_argument(
        "--references",
        default=_default("references"),
        help=f"comma-separated references: {', '.join(REFERENCES)}",
    )
    for flag, name, unit in (
        ("--duration", "duration", "simulated time per run, s"),
        ("--dt", "dt", "control period, s"),
        ("--Tc", "Tc", "predefined convergence time, s"),
        ("--mass-scale", "nominal_mass_scale", "nominal masses = this × true masses"),
    ):
        p.add_argument(flag, type=float, default=default_of(benchmark, name), help=unit, dest=name)
    p.add_argument(
        "--seed",
        type=int,
        default=default_of(benchmark, "seed"),
        help="seed of every run (sensor noise, tuner)",
    )
    p.add_argument(
        "--gains",
        default=_default("gains"),
        help="default, tuned or both: the class defaults and gains from ptc_ndof.tune",
    )
    p.add_argument(
        "--trials",
        type=int,
        default=default_of(benchmark, "trials"),
        help="tuner trials per cell (per cell and effort weight with --pareto)",
    )
    p.add_argument(
        "--objective",
        default=default_of(benchmark, "objective"),
        help="the tuner's objective for every cell (trade-off, balanced, tracking)",
    )
    p.add_argument(
        "--no-held-out",
        dest="held_out",
        action="store_false",
        help="no held-out rows (tuned gains on another reference, seed and sensor noise)",
    )
    p.add_argument(
        "--no-ablations",
        dest="ablations",
        action="store_false",
        help="no ablation rows (PTC-RLC without the Actor, Slotine-Li with Γ = 0)",
    )
    p.add_argument(
        "--pareto",
        action="store_true",
        help="tune every controller at several effort weights (on the first plant and "
        "reference) and draw the fronts of error against torque TV and peak torque "
        "(--figure, default pareto.png)",
    )
    p.add_argument(
        "--efforts",
        default=",".join(f"{e:g}" for e in EFFORTS),
        help="effort weights of the trade-off objective (with --pareto)",
    )
    p.add_argument(
        "--backend",
        default=default_of(benchmark, "backend"),
        help="processes (joblib), serial, dask or ray",
    )
    p.add_argument("--jobs", type=int, default=None, help="parallel workers (default: all cores)")
    p.add_argument(
        "--address",
        default=None,
        help="Dask scheduler or Ray cluster address (default: a local cluster)",
    )
    guard_args(p)
    time_limit_arg(p)
    p.add_argument(
        "--out",
        default=None,
        help="write the rows to this CSV (.parquet needs pyarrow), atomically",
    )
    p.add_argument(
        "--figure",
        default=None,
        help="write the figure (error against torque "
        "TV, one panel per robot; with --pareto the fronts) to this file, e.g. benchmark.png",
    )
    p.add_argument("--json", action="store_true", help="print the rows as one JSON array")
    p.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    p.add_argument(
        "--pivot",
        default=None,
        metavar="METRIC[,METRIC...]",
        help="print each METRIC (e.g. ss_rms,torque_tv) as one row per robot × plant × check "
        "and one column per controller, 'default → tuned' in each cell, instead of one row "
        "per run",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _status(row: dict[str, Any]) -> str:
    if row.get("status") == "diverged" and row.get("diverged_at") is not None:
        where = (
            ""
            if row.get("diverged_joint") is None
            else f" j{row['diverged_joint']} {row.get('diverged_what')}"
        )
        return f"diverged@{fmt(row['diverged_at'])}s{where}"
    return str(row.get("status"))


def _cells(table: Any) -> tuple[list[str], list[list[str]]]:
    """Header and cells: the axes that vary (robot and controller always), status, metrics."""
    axes = [
        a
        for a in AXES
        if a in ("robot", "controller") or len({str(r.get(a)) for r in table.rows}) > 1
    ]
    head = [*axes, "status", *(f"{m} [{_UNITS.get(m, '-')}]" for m in _COLUMNS)]
    cells = [
        [str(row.get(a)) for a in axes] + [_status(row)] + [fmt(row.get(m)) for m in _COLUMNS]
        for row in table.rows
    ]
    return head, cells


def text_table(table: Any) -> str:
    """The rows as aligned text columns."""
    return _text(*_cells(table))


def markdown_table(table: Any) -> str:
    """The rows as a GitHub Markdown table (what the README shows)."""
    return _markdown(*_cells(table))


def pivot_table(table: Any, metric: str, markdown: bool = True) -> str:
    """``metric`` per robot × plant × reference × check (rows) and controller (columns), each
    cell "default → tuned" (the gain sets the table has)."""
    from ptc_ndof.viz.palette import controller_label

    rows = table.rows
    if metric not in table.columns:
        raise ParameterError(f"--pivot: no column {metric!r}; metrics: {', '.join(METRIC_COLUMNS)}")
    ctrls = list(dict.fromkeys(r["controller"] for r in rows))
    keys = list(dict.fromkeys((r["robot"], r["plant"], r["reference"], r["check"]) for r in rows))
    sets = [g for g in ("default", "tuned") if any(r["gains"] == g for r in rows)]
    index = {
        (r["robot"], r["plant"], r["reference"], r["check"], r["controller"], r["gains"]): r
        for r in rows
    }

    def cell(key: tuple[Any, ...], ctrl: str) -> str:
        got = [index.get((*key, ctrl, g)) for g in sets]
        return " → ".join(
            fmt(r.get(metric)) if r and r.get("status") == "complete" else "-" for r in got
        )

    unit = _UNITS.get(metric, "-")
    head = [
        "robot",
        "plant",
        "reference",
        "check",
        *(f"{controller_label(c.split(':')[0])}{c[len(c.split(':')[0]) :]}" for c in ctrls),
    ]
    body = [[*map(str, key), *(cell(key, c) for c in ctrls)] for key in keys]
    title = f"{metric} [{unit}], {' → '.join(sets)}"
    return title + "\n" + (_markdown(head, body, left=4) if markdown else _text(head, body))


def _text(head: list[str], cells: list[list[str]]) -> str:
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(head)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(head, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(cell, widths, strict=True)) for cell in cells]
    return "\n".join(lines)


def _markdown(head: list[str], cells: list[list[str]], left: int = 2) -> str:
    """A Markdown table, the first ``left`` columns left-aligned, the others right-aligned."""
    lines = [
        "| " + " | ".join(head) + " |",
        "|" + "|".join("---" if i < left else "---:" for i in range(len(head))) + "|",
    ]
    lines += ["| " + " | ".join(cell) + " |" for cell in cells]
    return "\n".join(lines)


def cmd_benchmark(args: argparse.Namespace) -> int:
    if args.pareto:
        return _cmd_pareto(args)
    guard = DivergenceGuard(max_velocity=args.max_velocity, max_error=args.max_error)
    if args.out:  # before the runs, not after: the place, the format, pyarrow for Parquet
        check_table_path(args.out)
    if args.figure:
        check_figure_path(args.figure, "--figure")
    counter = None if args.quiet or args.json else _Counter()
    options = dict(
        robots=args.robots,
        controllers=args.controllers,
        plants=args.plants,
        references=args.references,
        duration=args.duration,
        dt=args.dt,
        Tc=args.Tc,
        nominal_mass_scale=args.nominal_mass_scale,
        seed=args.seed,
        gains=args.gains,
        trials=args.trials,
        objective=args.objective,
        held_out=HeldOut() if args.held_out else None,
        ablations=args.ablations,
        backend=args.backend,
        n_jobs=args.jobs,
        client=args.address,
        guard=guard,
        time_limit=args.time_limit,
    )
    try:
        table = benchmark(**options, progress=counter)
    finally:
        if counter is not None:
            counter.close()
    saved = [save_table(table, args.out)] if args.out else []
    if args.figure:
        benchmark_figure(table, args.figure)
        saved.append(args.figure)
    if args.json:
        print(json.dumps(table.to_records()))
        return 0
    if args.pivot:
        for metric in args.pivot.split(","):
            print(pivot_table(table, metric.strip(), args.markdown) + "\n")
    else:
        print(markdown_table(table) if args.markdown else text_table(table))
    meta = table.meta
    rnea = ", ".join(f"{k} {v:.2f} µs" for k, v in meta["rnea_us"].items())
    print(
        f"{len(table)} runs, {len(table.failed)} failed, {meta['elapsed']:.1f} s "
        f"(tuning {meta['tuning_elapsed']:.1f} s; {meta['backend']}, {meta['n_jobs']} jobs); "
        f"one pin.rnea: {rnea}"
    )
    if meta.get("held_out"):
        print(f"held out: {meta['held_out']}")
    print()
    for line in findings(table):
        print(f"- {line}")
    for path in saved:
        print(f"saved {path}")
    return 0


def _cmd_pareto(args: argparse.Namespace) -> int:
    figure = args.figure or "pareto.png"
    for path, kind in ((args.out, "--out table"), (figure, "--figure")):
        if path:
            check_writable(path, kind)
    efforts = [float(e) for e in str(args.efforts).split(",") if e.strip()]
    counter = None if args.quiet or args.json else _Counter()
    try:
        table = pareto(
            robots=args.robots,
            controllers=args.controllers,
            plant=args.plants.split(",")[0],
            reference=args.references.split(",")[0],
            efforts=efforts,
            trials=args.trials,
            duration=args.duration,
            dt=args.dt,
            Tc=args.Tc,
            nominal_mass_scale=args.nominal_mass_scale,
            seed=args.seed,
            backend=args.backend,
            n_jobs=args.jobs,
            client=args.address,
            progress=counter,
        )
    finally:
        if counter is not None:
            counter.close()
    saved: list[Any] = [save_table(table, args.out)] if args.out else []
    pareto_figure(table, figure)
    saved.append(figure)
    if args.json:
        print(json.dumps(table.to_records()))
        return 0
    print(_pareto_table(table, args.markdown))
    meta = table.meta
    print(
        f"{len(table)} trials, {meta['elapsed']:.1f} s ({meta['backend']}, {meta['n_jobs']} "
        f"jobs); {meta['plant']}, {meta['reference']}, {meta['duration']:g} s runs"
    )
    print()
    for line in verdicts(table):
        print(f"- {line}")
    for path in saved:
        print(f"saved {path}")
    return 0


_PARETO_COLUMNS = ("robot", "controller", "effort", "ss_rms", "torque_tv", "peak_torque")


def _pareto_table(table: Any, markdown: bool) -> str:
    """The default gains and the gain set chosen at each effort weight, per robot and law."""
    chosen = [r for r in table.rows if r.get("chosen") or r.get("effort") is None]
    head = [c if c not in _UNITS else f"{c} [{_UNITS[c]}]" for c in _PARETO_COLUMNS]
    cells = [
        [
            ("default" if r.get(c) is None else fmt(r.get(c))) if c == "effort" else fmt(r.get(c))
            for c in _PARETO_COLUMNS
        ]
        for r in chosen
    ]
    return _markdown(head, cells) if markdown else _text(head, cells)


class _Counter:
    """Progress bar over the runs, opened on the first report (which gives the total)."""

    def __init__(self) -> None:
        self.started = False
        self.update: Any = None
        self.bar: Any = None

    def __call__(self, done: int, total: int, row: dict[str, Any]) -> None:
        if not self.started:
            self.started = True
            self.update, self.bar = run_counter(total, None)
        if self.update is not None:
            self.update(done, total, row)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


COMMANDS = [(add_benchmark, cmd_benchmark)]
