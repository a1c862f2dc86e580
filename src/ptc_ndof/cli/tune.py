"""``ptc-ndof tune``: search the controller's gains in simulation on the scenario's own plant."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ptc_ndof.cli.common import fmt, scenario, scenario_args, time_limit_arg
from ptc_ndof.errors import OutputError, PtcError


def add_tune(sub: Any) -> None:
    from ptc_ndof.studies.tune import BACKENDS, OBJECTIVES

    p = sub.add_parser(
        "tune",
        help="tune the controller's gains in closed-loop simulation "
        "(Optuna TPE) and compare them with the defaults",
    )
    scenario_args(p)
    p.add_argument("--trials", type=int, default=32, help="optimiser trials")
    p.add_argument("--objective", default="balanced", help=", ".join(OBJECTIVES))
    p.add_argument("--backend", default="processes", help=", ".join(BACKENDS))
    p.add_argument(
        "--n-jobs",
        type=int,
        default=None,
        help="workers a batch of trials is split over (default: every core)",
    )
    p.add_argument(
        "--batch-size",
        type=int,
        default=None,
        help="trials asked at once and run in lockstep (default: max(8, --n-jobs))",
    )
    p.add_argument("--tune-seed", type=int, default=0, help="seed of the optimiser")
    p.add_argument(
        "--fix",
        action="append",
        default=[],
        metavar="NAME",
        help="do not search this parameter (keep the scenario's value; repeatable)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: params, metrics, default_metrics, ...",
    )
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="write trials.csv, convergence.png and tune.json into DIR (all or nothing); "
        "finished trials go to DIR.partial.jsonl as they come back, so Ctrl-C keeps them",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="replay the trials of --out's journal and run only the missing ones",
    )
    time_limit_arg(p, "trial")


def cmd_tune(args: argparse.Namespace) -> int:
    from ptc_ndof.cli.common import guard
    from ptc_ndof.studies.tune import TUNING_GUARD, tune

    scn = scenario(args)
    base = guard(args)
    trial_guard = type(base)(
        max_velocity=min(base.max_velocity, TUNING_GUARD.max_velocity),
        max_error=min(base.max_error, TUNING_GUARD.max_error),
        check_every=TUNING_GUARD.check_every,
    )
    fixed = _resolved(args.fix, scn)

    def report(done: int, total: int, best: float) -> None:
        if not args.quiet and not args.json:
            print(f"  {done}/{total} trials, best objective {fmt(best)}", file=sys.stderr)

    if args.resume and not args.out:
        raise PtcError("--resume needs --out (the folder whose journal is replayed)")
    try:
        found = tune(
            scn,
            trials=args.trials,
            objective=args.objective,
            backend=args.backend,
            seed=args.tune_seed,
            fixed=fixed,
            n_jobs=args.n_jobs,
            batch_size=args.batch_size,
            guard=trial_guard,
            progress=report,
            out=args.out,
            resume=args.resume,
            time_limit=args.time_limit,
        )
    except OutputError as exc:  # the trials ran: show them before the error
        if getattr(exc, "result", None) is not None:
            _show(exc.result, scn, args.json)  # type: ignore[attr-defined]
        raise
    _show(found, scn, args.json)
    if found.meta["status"] == "interrupted":
        _report_interrupted(found, args.out)
        return 130
    written = found.meta.get("written") or []
    if written and not args.json:
        print(f"wrote {', '.join(str(p) for p in written)}")
    return 0


def _show(found: Any, scn: Any, as_json: bool) -> None:
    if as_json:
        print(json.dumps(found.to_dict()))
    else:
        _print(found, scn)


def _report_interrupted(found: Any, out: str | None) -> None:
    from ptc_ndof.studies.tune import journal_path

    meta = found.meta
    kept = (
        f"{meta['trials_done']} finished trials kept in {journal_path(out)}; rerun with "
        "--resume to go on"
        if out
        else "give --out DIR to keep the trials of an interrupted tune"
    )
    print(
        f"ptc-ndof: tune interrupted after {meta['trials_done']} of {meta['trials']} trials "
        f"(the best so far is above); {kept}",
        file=sys.stderr,
    )


def _resolved(names: list[str], scn: Any) -> dict[str, Any]:
    """``--fix NAME``: the scenario's resolved value of NAME (unknown names: tune says so)."""
    if not names:
        return {}
    params = scn.build().controller.params
    return {name: getattr(params, name, None) for name in names}


def _print(found: Any, scn: Any) -> None:
    from ptc_ndof.studies.tune import JSON_METRICS

    meta = found.meta
    done = (
        f"{meta['trials']} trials"
        if meta.get("status") != "interrupted"
        else f"{meta['trials_done']} of {meta['trials']} trials (interrupted)"
    )
    print(
        f"{scn.robot} · {scn.controller} · {scn.duration:g} s · {done} on "
        f"{meta['backend']} ({meta['n_jobs']} jobs) in {meta['wall_time']:.1f} s · "
        f"{meta['pruned']} pruned · best: {found.source}"
    )
    print(f"objective: tuned {fmt(found.objective)}, defaults {fmt(found.default_objective)}")
    print(f"{'metric':<16}{'tuned':>12}{'defaults':>12}")
    for key in JSON_METRICS:
        print(
            f"{key:<16}{fmt(found.metrics.get(key)):>12}{fmt(found.default_metrics.get(key)):>12}"
        )
    print("params: " + ", ".join(f"{k}={_short(v)}" for k, v in found.params.items()))


def _short(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(fmt(float(x)) for x in value) + "]"
    return fmt(float(value)) if isinstance(value, (int, float)) else str(value)


COMMANDS = [(add_tune, cmd_tune)]
