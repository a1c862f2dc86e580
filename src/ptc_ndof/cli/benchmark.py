"""``ptc-ndof benchmark``: robots × plants × references × controllers, one row each, a table
(text, Markdown or JSON), a CSV/Parquet file and the error-against-smoothness figure."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ptc_ndof.cli.common import UNITS, default_of, fmt, guard_args, time_limit_arg
from ptc_ndof.controllers import CONTROLLERS
from ptc_ndof.plant import ENGINES
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.simulation.references import REFERENCES
from ptc_ndof.studies.benchmark import AXES, METRIC_COLUMNS, benchmark, benchmark_figure, save_table
from ptc_ndof.studies.sweep.journal import check_table_path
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
        description="Run every robot × plant × reference × controller (× default/tuned gains) "
        "on the paper's 1.8× mass mismatch and print one row per run. Specs: a controller "
        "NAME[:PARAM=VALUE...] (e.g. ctpd:kp=400), a plant ENGINE[:FIELD=VALUE...] "
        "(e.g. mujoco:damping=0.5:armature=0.01). A run that diverges is a row with its "
        "status, time and joint; the others go on.",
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
        "--tuned",
        action="store_true",
        help="also run every controller with gains from ptc_ndof.studies.tune (gains=tuned)",
    )
    p.add_argument(
        "--trials",
        type=int,
        default=default_of(benchmark, "trials"),
        help="tuner trials per cell (with --tuned)",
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
        "TV, one panel per robot) to this file, e.g. benchmark.png",
    )
    p.add_argument("--json", action="store_true", help="print the rows as one JSON array")
    p.add_argument("--markdown", action="store_true", help="print the table as Markdown")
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
    head, cells = _cells(table)
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(head)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(head, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(cell, widths, strict=True)) for cell in cells]
    return "\n".join(lines)


def markdown_table(table: Any) -> str:
    """The rows as a GitHub Markdown table (what the README shows)."""
    head, cells = _cells(table)
    lines = [
        "| " + " | ".join(head) + " |",
        "|" + "|".join("---" if i < 2 else "---:" for i in range(len(head))) + "|",
    ]
    lines += ["| " + " | ".join(cell) + " |" for cell in cells]
    return "\n".join(lines)


def cmd_benchmark(args: argparse.Namespace) -> int:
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
        tuned=args.tuned,
        trials=args.trials,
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
    print(markdown_table(table) if args.markdown else text_table(table))
    meta = table.meta
    rnea = ", ".join(f"{k} {v:.2f} µs" for k, v in meta["rnea_us"].items())
    print(
        f"{len(table)} runs, {len(table.failed)} failed, {meta['elapsed']:.1f} s "
        f"({meta['backend']}, {meta['n_jobs']} jobs); one pin.rnea: {rnea}"
    )
    for path in saved:
        print(f"saved {path}")
    return 0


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
