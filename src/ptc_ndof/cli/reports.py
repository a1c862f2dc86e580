"""``ptc-ndof figures`` and ``bench``: the paper's figure set and the timing benchmarks."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ptc_ndof.cli.common import UNITS, default_of, fmt

FIGURE_KEYS = ("ss_start", "ss_rms", "e_at_Tc", "overshoot", "torque_tv", "peak_torque")


def add_figures(sub: Any) -> None:
    from ptc_ndof.studies.figures import FIGURE_ROBOTS, figure_plan, generate

    p = sub.add_parser("figures", help="regenerate the paper's Figures 3-10 as PNG files")
    p.add_argument("--out", default="figures", help="output directory (created)")
    p.add_argument(
        "--robot",
        default=default_of(figure_plan, "robot"),
        help="the paper's two-link arm, panda, or any robot spec",
    )
    p.add_argument(
        "--all", action="store_true", help=f"the figure sets of {' and '.join(FIGURE_ROBOTS)}"
    )
    p.add_argument(
        "--duration",
        type=float,
        default=default_of(generate, "duration"),
        help="simulated time of each run, s (the Tc sweep runs at most 10 s)",
    )
    p.add_argument("--dt", type=float, default=default_of(generate, "dt"), help="control period, s")
    p.add_argument(
        "--dpi",
        type=int,
        default=None,
        help="resolution of the PNG files (default: ptc_ndof.viz.plots.DPI)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bars")


def cmd_figures(args: argparse.Namespace) -> int:
    from ptc_ndof.simulation import metrics
    from ptc_ndof.studies.figures import FIGURE_ROBOTS, generate
    from ptc_ndof.support.atomic import check_writable

    check_writable(args.out, "--out folder", folder=True)  # before the runs, not after
    robots = FIGURE_ROBOTS if args.all else (args.robot,)
    report = generate(
        args.out,
        robots=robots,
        duration=args.duration,
        dt=args.dt,
        progress=False if args.quiet else None,
        dpi=args.dpi,
    )
    for path in report.paths:
        print(f"wrote {path}")
    width = max((len(k) for k in report.results), default=3) + 2
    head = (
        "run".ljust(width)
        + "".join(f"{k} [{UNITS.get(k, '-')}]".rjust(22) for k in FIGURE_KEYS)
        + "  status"
    )
    print(head)
    print("-" * len(head))
    for key, result in report.results.items():
        summary = metrics.summary(result)
        print(
            key.ljust(width)
            + "".join(fmt(summary[k]).rjust(22) for k in FIGURE_KEYS)
            + f"  {result.meta.get('status', '?')}"
        )
    if report.interrupted:
        print(
            f"ptc-ndof: interrupted: wrote {len(report.paths)} figures, skipped "
            f"{len(report.skipped)} ({', '.join(report.skipped)})",
            file=sys.stderr,
        )
        return 130
    return 0


def add_bench(sub: Any) -> None:
    from ptc_ndof.studies.bench import add_step_arguments, bench_scaling

    p = sub.add_parser(
        "bench",
        help="time the control step and the simulation loop "
        "(ratios to pin.rnea / pin.aba), or the DOF scaling with --scaling",
    )
    add_step_arguments(p)
    p.add_argument(
        "--scaling",
        action="store_true",
        help="chain:n scaling study instead (log-log exponent, PNG + JSON)",
    )
    p.add_argument(
        "--n",
        default=",".join(str(n) for n in default_of(bench_scaling, "ns")),
        help="chain sizes for --scaling",
    )
    p.add_argument("--out", default="benchmarks/out", help="output directory for --scaling")
    p.add_argument(
        "--batch",
        action="store_true",
        help="the batched engine instead: run_batch state-step vs rneaInParallel + "
        "abaInParallel per state, and the many-run workloads (tune, sweep, runs)",
    )
    p.add_argument("--batch-size", type=int, default=64, help="variants of --batch (B)")
    p.add_argument("--threads", default="1,2", help="thread counts of --batch (comma-separated)")
    p.add_argument(
        "--tune-trials",
        type=int,
        default=100,
        help="trials of the tune workload of --batch (0: skip it)",
    )
    p.add_argument("--save", default=None, help="also write the --batch report as JSON here")


def cmd_bench(args: argparse.Namespace) -> int:
    from ptc_ndof.studies import bench

    def progress(step: str) -> None:
        print(f"... {step}", file=sys.stderr)

    if args.batch:
        from ptc_ndof.cli.common import numbers
        from ptc_ndof.studies.bench.batch import bench_batch, format_batch_report
        from ptc_ndof.support.atomic import check_writable, write_text
        from ptc_ndof.support.validation import integer

        threads = [
            integer("--threads", x, 1, integral_floats=True)
            for x in numbers("--threads", args.threads) or ()
        ]
        if args.save:
            check_writable(args.save, "--save file")
        report = bench_batch(
            batch=integer("--batch-size", args.batch_size, 1),
            threads=threads,
            rounds=integer("--rounds", min(args.rounds, 30), 1),
            tune_trials=max(0, int(args.tune_trials)),
            workloads=not args.no_long,
            progress=progress,
        )
        text = format_batch_report(report)
        if args.save:
            write_text(args.save, json.dumps(report, indent=1) + "\n", kind="JSON")
    elif args.scaling:
        report = bench.scaling_report_from_args(args, progress=progress)
        text = bench.format_scaling_report(report)
    else:
        report = bench.step_report_from_args(args, progress=progress)
        text = bench.format_step_report(report)
    print(json.dumps(report, indent=1) if args.json else text)
    return 0


COMMANDS = [(add_figures, cmd_figures), (add_bench, cmd_bench)]
