"""``ptc-ndof run``, ``compare`` and ``robots``: one scenario, several controllers on it, names."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import Any

from ptc_ndof.cli.common import (
    JSON_KEYS,
    UNITS,
    fmt,
    json_number,
    params,
    partial_path,
    run_reporting,
    scenario,
    scenario_args,
    split_names,
    table,
)
from ptc_ndof.errors import OutputError, ParameterError, PtcError, SimulationDiverged
from ptc_ndof.scenario import Scenario
from ptc_ndof.support.atomic import check_writable

COMPARED = ("ptc-rlc", "baseline", "ntsmc")
"""The controllers ``compare`` runs by default (the paper's comparison)."""


def add_run(sub: Any) -> None:
    p = sub.add_parser("run", help="simulate one controller and print its metrics")
    scenario_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object of metrics")
    p.add_argument("--out", default=None, help="directory to write result.npz into")
    p.add_argument(
        "--certify",
        action="store_true",
        help="print the Lemma 1 gain certificate estimated from the run",
    )


def cmd_run(args: argparse.Namespace) -> int:
    """Exit 0, or 130 after Ctrl-C (the partial run is saved as ``<controller>_partial.npz``
    and its metrics printed); a result that cannot be saved is reported after the metrics."""
    from ptc_ndof.simulation import metrics

    scn = scenario(args)
    if args.out:
        check_writable(args.out, "--out folder", folder=True)  # before the run, not after
    result = run_reporting(scn, args)
    summary = metrics.summary(result)
    interrupted = result.meta.get("status") == "interrupted"
    failure: OutputError | None = None
    if args.out:
        try:
            path = result.save(
                partial_path(args.out, scn.controller)
                if interrupted
                else Path(args.out) / f"{scn.controller}.npz"
            )
            if not args.json:
                print(f"saved {path}")
        except OutputError as exc:  # print the metrics first: the run is not lost
            failure = exc
    certificate = None
    if args.certify:
        from ptc_ndof.design.certify import certify

        certificate = certify(result)
    notes = metrics.nan_reasons(result, summary)
    if args.json:
        out: dict[str, Any] = {k: json_number(summary[k]) for k in JSON_KEYS}
        out["status"] = result.meta.get("status", "complete")
        out["units"] = {k: UNITS[k] for k in JSON_KEYS}
        out["nan_reasons"] = notes
        if certificate is not None:
            out["certificate"] = certificate.to_dict()
        print(json.dumps(out))
    else:
        print(
            f"{scn.robot} · {scn.reference} · {scn.duration:g} s · "
            f"Tc = {scn.Tc:g} s · status {result.meta['status']}"
        )
        print(f"steady state: t ≥ {fmt(summary['ss_start'])} s (ss_rms, ss_max, chatter_index)")
        print(table({scn.controller: summary}, {scn.controller: notes}))
        if certificate is not None:
            print()
            print(certificate)
    if failure is not None:
        raise failure
    if interrupted:
        print(
            f"ptc-ndof: interrupted at t = {_t_end(result):.3g} s"
            + (f"; partial result saved to {path}" if args.out else ""),
            file=sys.stderr,
        )
        return 130
    return 0


def _t_end(result: Any) -> float:
    return float(result.t[-1]) if result.t.size else 0.0


def add_compare(sub: Any) -> None:
    p = sub.add_parser("compare", help=f"run {', '.join(COMPARED)} side by side")
    scenario_args(p, controller=False)
    p.add_argument(
        "--controllers", default=",".join(COMPARED), help="comma-separated controller names"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object per controller")
    p.add_argument("--out", default=None, help="directory to write one npz per controller")
    p.add_argument(
        "--figures",
        default="figures",
        metavar="DIR",
        help="directory for the comparison PNGs (tracking per joint, error norm, torques)",
    )
    p.add_argument("--no-figures", action="store_true", help="write no figures")


def _fields(controller: str) -> set[str]:
    from ptc_ndof.controllers import controller_class

    return {f.name for f in dataclasses.fields(controller_class(controller).Params)}


def own_params(scn: Scenario) -> Scenario:
    """``scn`` keeping only the ``--param`` overrides its controller has (fields of its Params
    dataclass): ``--param k=20`` tunes PTC-RLC and the Baseline, not NTSMC."""
    known = _fields(scn.controller)
    kept = {k: v for k, v in scn.controller_params.items() if k in known}
    return scn if kept == scn.controller_params else scn.with_params(controller_params=kept)


def _check_overrides(overrides: dict[str, Any], names: list[str]) -> None:
    """ParameterError for a ``--param`` that none of the compared controllers has."""
    known = set().union(*(_fields(name) for name in names))
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ParameterError(
            f"unknown parameter(s) {unknown} for {', '.join(names)}; known: "
            f"{', '.join(sorted(known))}"
        )


def compare_figures(results: dict[str, Any], out: Path) -> list[Path]:
    """Tracking per joint (at most 7), ‖e1‖ with Tc, torques: the paper's Figs 3-6."""
    from ptc_ndof.viz import plots

    out.mkdir(parents=True, exist_ok=True)
    n = next(iter(results.values())).n
    written = []
    for joint in range(min(n, 7)):
        path = out / f"compare_tracking_joint{joint + 1}.png"
        plots.plot_tracking(results, joint, path)
        written.append(path)
    for name, draw in (("error_norm", plots.plot_error_norm), ("torques", plots.plot_torques)):
        path = out / f"compare_{name}.png"
        draw(results, path)
        written.append(path)
    return written


def _run_all(
    args: argparse.Namespace, names: list[str]
) -> tuple[dict[str, Any], dict[str, SimulationDiverged]]:
    """Run every controller (a bar of runs on a terminal); a diverging one is reported on
    stderr and the others go on; stops after a Ctrl-C'd run. Returns the results (partial
    ones included) and the divergences."""
    from ptc_ndof.support.progress import progress_bar

    results: dict[str, Any] = {}
    diverged: dict[str, SimulationDiverged] = {}
    bar = progress_bar(len(names), False if args.quiet else None, desc="compare")
    try:
        for name in names:
            if bar is not None:
                bar.set_postfix_str(name)
            try:
                result = run_reporting(own_params(scenario(args, controller=name)), args)
            except PtcError as exc:
                cause = exc if isinstance(exc, SimulationDiverged) else exc.__cause__
                if not isinstance(cause, SimulationDiverged):
                    raise
                print(f"ptc-ndof: {name}: {' '.join(str(exc).split())}", file=sys.stderr)
                diverged[name] = cause
                if cause.result is not None and cause.result.t.size:
                    results[name] = cause.result
                continue
            finally:
                if bar is not None:
                    bar.update(1)
            results[name] = result
            if args.out:
                result.save(Path(args.out) / f"{name}.npz")
            if result.meta.get("status") == "interrupted":  # Ctrl-C: keep what ran, stop
                print(
                    f"interrupted during {name} at t = {_t_end(result):.3g}"
                    " s; its row is the partial run",
                    file=sys.stderr,
                )
                break
    finally:
        if bar is not None:
            bar.close()
    return results, diverged


def _rows(
    names: list[str], results: dict[str, Any], diverged: dict[str, Any]
) -> dict[str, dict[str, Any]]:
    """Metric rows of the runs (a diverged run: its partial result, or NaN without one),
    with a status row when a run did not complete."""
    from ptc_ndof.simulation import metrics

    rows: dict[str, dict[str, Any]] = {}
    for name in names:
        if name in results:
            rows[name] = {
                "status": results[name].meta.get("status", "complete"),
                **metrics.summary(results[name]),
            }
        elif name in diverged:
            rows[name] = {"status": "diverged", **dict.fromkeys(metrics.METRICS, math.nan)}
    if all(row["status"] == "complete" for row in rows.values()):
        rows = {name: {k: v for k, v in row.items() if k != "status"} for name, row in rows.items()}
    return rows


def _nan_reasons(result: Any, row: dict[str, Any]) -> dict[str, str]:
    """Why the metrics of a row are nan (a diverged run without a partial result: that)."""
    from ptc_ndof.simulation import metrics

    if result is None:
        return {"all": "the run diverged before its first logged step"}
    return metrics.nan_reasons(result, {k: row[k] for k in JSON_KEYS})


def cmd_compare(args: argparse.Namespace) -> int:
    """Exit 0, or 2 when a controller diverged (after printing every row)."""
    names = split_names(args.controllers)
    if not names:
        raise ParameterError("--controllers is empty; give e.g. ptc-rlc,baseline")
    _check_overrides(params(args.param), names)
    if args.out:
        check_writable(args.out, "--out folder", folder=True)
    if not args.no_figures:
        check_writable(args.figures, "--figures folder", folder=True)
    results, diverged = _run_all(args, names)
    rows = _rows(names, results, diverged)
    notes = {n: _nan_reasons(results.get(n), r) for n, r in rows.items()}
    if args.json:
        print(
            json.dumps(
                {
                    n: {
                        "status": results[n].meta.get("status", "complete")
                        if n in results
                        else "diverged",
                        **{k: json_number(r[k]) for k in JSON_KEYS},
                        "units": {k: UNITS[k] for k in JSON_KEYS},
                        "nan_reasons": notes[n],
                    }
                    for n, r in rows.items()
                }
            )
        )
    elif rows:
        first = scenario(args, controller=names[0])
        print(f"{first.robot} · {first.reference} · {first.duration:g} s · Tc = {first.Tc:g} s")
        print(table(rows, notes))
    if not args.no_figures and results:
        written = compare_figures(results, Path(args.figures))
        if not args.json:
            print(f"figures: {', '.join(str(p) for p in written)}")
    if diverged:
        print(
            f"ptc-ndof: error: {', '.join(diverged)} diverged (see above; partial rows shown)",
            file=sys.stderr,
        )
        return 2
    return 0


def add_robots(sub: Any) -> None:
    sub.add_parser(
        "robots",
        help="list the robot names --robot accepts (any case), with every "
        "example-robot-data arm that loads and its DOF",
    )


def cmd_robots(args: argparse.Namespace) -> int:
    from ptc_ndof.model import available_robots
    from ptc_ndof.model.loading import robot_dofs

    names = available_robots()
    dofs = robot_dofs()
    for name, text in names.items():
        print(f"{name:<16} {_dof(dofs.get(name)):<18} {text}")
    others = {name: dof for name, dof in dofs.items() if name not in names}
    if others:
        print()
        print("Other fixed-base example-robot-data models (each loads by its name):")
        for name, dof in others.items():
            print(f"{name:<28} {_dof(dof)}")
    return 0


def _dof(dof: tuple[int, int, int] | None) -> str:
    """'7 DOF (+2 locked)', '6 DOF (nq = 9)' or '' for a pattern such as chain:N."""
    if dof is None:
        return ""
    nv, locked, nq = dof
    notes = [f"+{locked} locked"] if locked else []
    notes += [f"nq = {nq}, continuous joints"] if nq != nv + locked else []
    return f"{nv} DOF" + (f" ({'; '.join(notes)})" if notes else "")


COMMANDS = [(add_run, cmd_run), (add_compare, cmd_compare), (add_robots, cmd_robots)]
