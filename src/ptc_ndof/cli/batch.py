"""``ptc-ndof sweep`` and ``study``: many runs in parallel, a table (and a figure) out."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ptc_ndof.cli.common import (
    default_of,
    fmt,
    guard,
    parse_value,
    scenario,
    scenario_args,
    split_names,
    time_limit_arg,
)
from ptc_ndof.errors import PtcError
from ptc_ndof.scenario import Scenario
from ptc_ndof.studies.paper import CONTROLLERS as STUDY_CONTROLLERS
from ptc_ndof.studies.paper import STUDIES, get_study, run_study, summary_lines
from ptc_ndof.studies.sweep import expand_grid, journal_path, sweep
from ptc_ndof.studies.sweep.journal import check_table_path, read_csv_rows
from ptc_ndof.support.atomic import check_writable
from ptc_ndof.support.progress import run_counter

SWEEP_COLUMNS = ("status", "ss_start", "e_at_Tc", "ss_rms", "torque_tv", "wall_time")


def _parallel_args(p: argparse.ArgumentParser, seeds: int) -> None:
    p.add_argument("--seeds", type=int, default=seeds, help="number of seeds per combination")
    p.add_argument("--jobs", type=int, default=None, help="parallel workers (default: all cores)")
    p.add_argument(
        "--backend",
        default=default_of(sweep, "backend"),
        help="processes (joblib), serial, dask or ray",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Dask scheduler or Ray cluster address (default: a local cluster)",
    )


def _sweep_table(table: Any) -> str:
    keys = ["run", *table.params, "seed", *SWEEP_COLUMNS]
    cells = [[fmt(row.get(k)) for k in keys] for row in table.rows]
    widths = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(keys)]
    lines = ["  ".join(k.rjust(w) for k, w in zip(keys, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(cell, widths, strict=True)) for cell in cells]
    return "\n".join(lines)


def add_sweep(sub: Any) -> None:
    p = sub.add_parser(
        "sweep",
        help="run every combination of parameter values × seeds, in parallel",
        description="--param NAME=V1,V2,... is a grid axis (repeatable): a Scenario field "
        "(Tc, duration, nominal_mass_scale, controller...), a controller parameter (k, eta_a) "
        "or a plant parameter (amplitude or plant.amplitude). A failed run is a row with its "
        "error, not the end of the sweep.",
    )
    scenario_args(p)
    _parallel_args(p, seeds=len(default_of(sweep, "seeds")))
    p.add_argument(
        "--out",
        default=None,
        help="CSV file to write (.parquet needs pyarrow); "
        "rows go to OUT's .partial.csv as runs finish, so Ctrl-C keeps them",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the rows already in --out (and its .partial.csv) and run only the missing ones",
    )
    time_limit_arg(p)
    p.add_argument("--json", action="store_true", help="print the rows as one JSON array")


def _grid_item(item: str) -> tuple[str, str]:
    if "=" not in item:
        raise PtcError(f"--param expects NAME=V1,V2,..., got {item!r}")
    name, text = item.split("=", 1)
    return name.strip(), text


def cmd_sweep(args: argparse.Namespace) -> int:
    grid = {
        name: [parse_value(v) for v in text.split(",") if v.strip()]
        for name, text in (_grid_item(item) for item in args.param)
    }
    base = scenario(argparse.Namespace(**{**vars(args), "param": []}))
    seeds = range(args.seed, args.seed + args.seeds)
    if args.resume and not args.out:
        raise PtcError("--resume needs --out (the table whose rows are kept)")
    if args.out:
        check_table_path(args.out)  # before any run, not after all of them
    callback, bar = run_counter(len(expand_grid(grid)) * len(seeds), False if args.quiet else None)
    try:
        table = sweep(
            base,
            grid,
            seeds=seeds,
            backend=args.backend,
            n_jobs=args.jobs,
            client=args.address,
            progress=callback,
            guard=guard(args),
            out=args.out,
            resume=args.resume,
            time_limit=args.time_limit,
        )
    except KeyboardInterrupt:
        if args.out:
            _report_interrupted(args.out)
        raise
    finally:
        if bar is not None:
            bar.close()
    path = args.out
    if args.json:
        print(json.dumps(table.to_records()))
        return 0
    print(_sweep_table(table))
    meta = table.meta
    print(
        f"{len(table)} runs, {len(table.failed)} failed, {meta['elapsed']:.1f} s "
        f"({meta['backend']}, {meta['n_jobs']} jobs)"
    )
    if meta.get("resumed") or meta.get("malformed"):
        print(
            f"{meta['resumed']} earlier rows kept, {meta['malformed']} malformed rows rerun",
            file=sys.stderr,
        )
    if args.out:
        print(f"saved {path}")
    return 0


def _report_interrupted(out: str) -> None:
    """Where the finished rows of an interrupted sweep are, and how to go on."""
    journal = journal_path(out)
    try:
        rows = len(read_csv_rows(journal))
    except (OSError, ValueError):
        rows = 0
    print(
        f"ptc-ndof: sweep interrupted: {rows} finished rows kept in {journal}; rerun with "
        "--resume to run only the missing ones",
        file=sys.stderr,
    )


def add_study(sub: Any) -> None:
    p = sub.add_parser(
        "study",
        help=f"ready-made studies: {', '.join(STUDIES)} (or all)",
        description="Run a study on the paper's two-link case (PTC-RLC and "
        "Baseline, sine reference) and write study_<name>.csv and .png.",
    )
    p.add_argument("name", help=f"{', '.join(STUDIES)} or all")
    p.add_argument("--out", default="studies", help="directory for the CSV and figure")
    p.add_argument(
        "--duration", type=float, default=Scenario.duration, help="simulated time per run, s"
    )
    p.add_argument(
        "--controllers",
        default=",".join(STUDY_CONTROLLERS),
        help="comma-separated controller names",
    )
    p.add_argument(
        "--values", default=None, help="comma-separated swept values (default: the study's)"
    )
    _parallel_args(p, seeds=len(default_of(run_study, "seeds")))
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def cmd_study(args: argparse.Namespace) -> int:
    names = list(STUDIES) if args.name == "all" else [get_study(args.name).name]
    values = None if args.values is None else parse_value(args.values + ",")
    if values is not None and (isinstance(values, str) or not values):
        raise PtcError(f"--values expects comma-separated numbers, got {args.values!r}")
    controllers = split_names(args.controllers)
    check_writable(args.out, "--out folder", folder=True)  # before any run
    for name in names:
        total = len(controllers) * len(values or get_study(name).values) * args.seeds
        callback, bar = run_counter(total, False if args.quiet else None)
        try:
            output = run_study(
                name,
                args.out,
                duration=args.duration,
                seeds=range(args.seeds),
                controllers=controllers,
                values=values,
                backend=args.backend,
                n_jobs=args.jobs,
                client=args.address,
                progress=callback,
            )
        finally:
            if bar is not None:
                bar.close()
        print(f"study {name}: {output.study.title}")
        print("\n".join(summary_lines(output)))
        print(f"saved {output.csv} and {output.figure} ({output.table.meta['elapsed']:.0f} s)")
    return 0


COMMANDS = [(add_sweep, cmd_sweep), (add_study, cmd_study)]
