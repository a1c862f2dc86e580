"""Command line: ``ptc-ndof run | compare | robots | ...``. Parsing and printing only.

Each subcommand is a pair ``_add_<name>(subparsers)`` / ``_cmd_<name>(args) -> int`` listed in
``COMMANDS``. Every :class:`~ptc_ndof.errors.PtcError`, every argument-parsing error and every
file-system error becomes a one-line message on stderr and exit code 2 (``--debug`` shows the
traceback).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ptc_ndof.errors import ParameterError, PtcError, SimulationDiverged, TrajectoryError

JSON_KEYS = ("ss_rms", "ss_max", "e_at_Tc", "settle_time", "overshoot", "torque_tv",
             "chatter_index", "peak_torque", "us_per_step")
UNITS = {"ss_rms": "rad", "ss_max": "rad", "e_at_Tc": "rad", "settle_time": "s",
         "overshoot": "rad", "torque_tv": "N·m/s", "chatter_index": "-", "peak_torque": "N·m",
         "us_per_step": "µs", "saturation": "-", "limit_violations": "samples"}


def _parse_value(text: str) -> Any:
    """'9.9' → 9.9, '1,2,3' → [1.0, 2.0, 3.0], 'true' → True, else the string."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    parts = [p for p in text.split(",") if p.strip()]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        return text
    return values[0] if len(values) == 1 and "," not in text else values


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``ptc-ndof run: error: <what> (see ptc-ndof run --help)``."""

    def error(self, message: str) -> Any:  # argparse's signature is NoReturn
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _scenario_args(p: argparse.ArgumentParser, *, controller: bool = True) -> None:
    p.add_argument("--robot", default="two-link",
                   help="shipped name, example-robot-data name, chain:N or a URDF path")
    p.add_argument("--lock", default=None, help="comma-separated joints to lock (default: "
                   "the robot's, e.g. the Panda's fingers); '' locks nothing")
    if controller:
        p.add_argument("--controller", default="ptc-rlc",
                       help="ptc-rlc, baseline, ntsmc or ctpd")
    p.add_argument("--reference", default="sine", help="sine, high-frequency, step, min-jerk, "
                   "or FILE.py:NAME / MODULE:NAME, a callable f(t) -> (q_ref, v_ref, a_ref)")
    p.add_argument("--q0", default=None, help="initial joint angles, comma-separated, rad")
    p.add_argument("--v0", default=None, help="initial joint velocities, comma-separated, rad/s")
    p.add_argument("--duration", type=float, default=50.0, help="simulated time, s")
    p.add_argument("--dt", type=float, default=1e-3, help="control period, s")
    p.add_argument("--Tc", type=float, default=4.5, help="predefined convergence time, s")
    p.add_argument("--mass-scale", type=float, default=1.8,
                   help="nominal masses = this × true masses")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="controller parameter override, e.g. --param k=20 (repeatable)")
    p.add_argument("--plant", action="append", default=[], metavar="NAME=VALUE",
                   help="true-plant option (PlantParams field), e.g. --plant noise_q=1e-3, "
                   "--plant delay_steps=2, --plant velocity_cutoff=50, --plant torque_limit=20")
    p.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    p.add_argument("--max-velocity", type=float, default=1e3,
                   help="divergence guard: stop when any |v| exceeds this, rad/s")
    p.add_argument("--max-error", type=float, default=1e2,
                   help="divergence guard: stop when any |e1| exceeds this, rad")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _params(items: list[str], flag: str = "--param") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise PtcError(f"{flag} expects NAME=VALUE, got {item!r}")
        name, value = item.split("=", 1)
        out[name.strip()] = _parse_value(value)
    return out


def _scenario(args: argparse.Namespace, controller: str | None = None) -> Any:
    from ptc_ndof.scenario import Scenario

    lock = None if args.lock is None else tuple(j for j in args.lock.split(",") if j)
    return Scenario(
        robot=args.robot, controller=controller or args.controller,
        reference=_reference(args.reference), duration=args.duration, dt=args.dt, Tc=args.Tc,
        nominal_mass_scale=args.mass_scale, controller_params=_params(args.param), lock=lock,
        plant=_params(args.plant, "--plant") or None, seed=args.seed,
        q0=_numbers("--q0", args.q0), v0=_numbers("--v0", args.v0),
    )


def _numbers(flag: str, text: str | None) -> tuple[float, ...] | None:
    """'0.5,0.5' → (0.5, 0.5); None stays None (the scenario's default)."""
    if text is None:
        return None
    try:
        return tuple(float(x) for x in text.split(","))
    except ValueError:
        raise ParameterError(f"{flag} expects comma-separated numbers, got {text!r}") from None


def _reference(text: str) -> Any:
    """A reference name, or the callable named by FILE.py:NAME or MODULE:NAME."""
    from ptc_ndof.references import REFERENCES

    if text in REFERENCES or ":" not in text:
        return text  # Scenario reports unknown names with the list of known ones
    where, _, name = text.rpartition(":")
    try:
        if where.endswith(".py"):
            import importlib.util

            spec = importlib.util.spec_from_file_location("_ptc_ndof_reference", where)
            if spec is None or spec.loader is None or not Path(where).is_file():
                raise FileNotFoundError(f"no file {where!r}")
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
        else:
            import importlib

            module = importlib.import_module(where)
        fn = getattr(module, name)
    except Exception as exc:
        raise TrajectoryError(
            f"cannot load the reference {text!r} ({type(exc).__name__}: {exc}); give "
            "FILE.py:NAME or MODULE:NAME of a callable f(t) -> (q_ref, v_ref, a_ref)"
        ) from exc
    if not callable(fn):
        raise TrajectoryError(f"the reference {text!r} is not callable")
    return fn


def _guard(args: argparse.Namespace) -> Any:
    from ptc_ndof.simulate import DivergenceGuard

    return DivergenceGuard(max_velocity=args.max_velocity, max_error=args.max_error)


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return f"{value:.3g}" if abs(value) >= 1e-3 or value == 0 else f"{value:.2e}"
    return str(value)


def _table(rows: dict[str, dict[str, Any]]) -> str:
    """Metric rows × one column per run."""
    names = list(rows)
    keys = list(next(iter(rows.values())))
    width = max(len(k) + len(UNITS.get(k, "")) + 3 for k in keys)
    head = "metric".ljust(width) + "".join(n.rjust(14) for n in names)
    lines = [head, "-" * len(head)]
    for key in keys:
        label = f"{key} [{UNITS.get(key, '')}]".ljust(width)
        lines.append(label + "".join(_fmt(rows[n][key]).rjust(14) for n in names))
    return "\n".join(lines)


def _add_run(sub: Any) -> None:
    p = sub.add_parser("run", help="simulate one controller and print its metrics")
    _scenario_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object of metrics")
    p.add_argument("--out", default=None, help="directory to write result.npz into")
    p.add_argument("--certify", action="store_true",
                   help="print the Lemma 1 gain certificate estimated from the run")


def _cmd_run(args: argparse.Namespace) -> int:
    from ptc_ndof import metrics

    scenario = _scenario(args)
    result = _run_reporting(scenario, args)
    summary = metrics.summary(result)
    if args.out:
        path = result.save(Path(args.out) / f"{scenario.controller}.npz")
        if not args.json:
            print(f"saved {path}")
    certificate = None
    if args.certify:
        from ptc_ndof.certify import certify

        certificate = certify(result)
    if args.json:
        out = {k: _json_number(summary[k]) for k in JSON_KEYS}
        if certificate is not None:
            out["certificate"] = certificate.to_dict()
        print(json.dumps(out))
    else:
        print(f"{scenario.robot} · {scenario.reference} · {scenario.duration:g} s · "
              f"Tc = {scenario.Tc:g} s · status {result.meta['status']}")
        print(_table({scenario.controller: summary}))
        if certificate is not None:
            print()
            print(certificate)
    return 0


def _run_reporting(scenario: Any, args: argparse.Namespace) -> Any:
    """Run with a progress bar unless --quiet; a divergence is reported, partial saved."""
    try:
        return scenario.run(progress=None if not args.quiet else False, guard=_guard(args))
    except SimulationDiverged as exc:
        out = getattr(args, "out", None)
        if out and exc.result is not None:
            path = exc.result.save(Path(out) / f"{scenario.controller}_partial.npz")
            raise PtcError(f"{exc} (partial result saved to {path})") from exc
        raise


def _json_number(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _add_compare(sub: Any) -> None:
    p = sub.add_parser("compare", help="run ptc-rlc, baseline and ntsmc side by side")
    _scenario_args(p, controller=False)
    p.add_argument("--controllers", default="ptc-rlc,baseline,ntsmc",
                   help="comma-separated controller names")
    p.add_argument("--json", action="store_true", help="print one JSON object per controller")
    p.add_argument("--out", default=None, help="directory to write one npz per controller")
    p.add_argument("--figures", default="figures", metavar="DIR",
                   help="directory for the comparison PNGs (tracking per joint, error norm, "
                   "torques); default: figures/")
    p.add_argument("--no-figures", action="store_true", help="write no figures")


def _compare_figures(results: dict[str, Any], out: Path) -> list[Path]:
    """Tracking per joint (at most 7), ‖e1‖ with Tc, torques: the paper's Figs 3-6."""
    import matplotlib.pyplot as plt

    from ptc_ndof.viz import plots

    out.mkdir(parents=True, exist_ok=True)
    n = next(iter(results.values())).n
    written = []
    for joint in range(min(n, 7)):
        path = out / f"compare_tracking_joint{joint + 1}.png"
        plt.close(plots.plot_tracking(results, joint, path))
        written.append(path)
    for name, draw in (("error_norm", plots.plot_error_norm), ("torques", plots.plot_torques)):
        path = out / f"compare_{name}.png"
        plt.close(draw(results, path))
        written.append(path)
    return written


def _cmd_compare(args: argparse.Namespace) -> int:
    from ptc_ndof import metrics
    from ptc_ndof.progress import progress_bar

    names = [c.strip() for c in args.controllers.split(",") if c.strip()]
    rows: dict[str, dict[str, Any]] = {}
    results: dict[str, Any] = {}
    bar = progress_bar(len(names), False if args.quiet else None, desc="compare")
    try:
        for name in names:
            if bar is not None:
                bar.set_postfix_str(name)
            scenario = _scenario(args, controller=name)
            if name not in ("ptc-rlc", "baseline"):  # --param overrides are PTC-RLC gains
                scenario = scenario.with_params(controller_params={})
            result = _run_reporting(scenario, args)
            rows[name] = metrics.summary(result)
            results[name] = result
            if args.out:
                result.save(Path(args.out) / f"{name}.npz")
            if bar is not None:
                bar.update(1)
            if result.meta.get("status") == "interrupted":  # Ctrl-C: keep what ran, stop
                print(f"interrupted during {name} at t = {result.t[-1] if result.t.size else 0:.3g}"
                      " s; its row is the partial run", file=sys.stderr)
                break
    finally:
        if bar is not None:
            bar.close()
    if args.json:
        print(json.dumps({n: {k: _json_number(r[k]) for k in JSON_KEYS} for n, r in rows.items()}))
    else:
        first = _scenario(args, controller=names[0])
        print(f"{first.robot} · {first.reference} · {first.duration:g} s · Tc = {first.Tc:g} s")
        print(_table(rows))
    if not args.no_figures and results:
        written = _compare_figures(results, Path(args.figures))
        if not args.json:
            print(f"figures: {', '.join(str(p) for p in written)}")
    return 0


def _add_robots(sub: Any) -> None:
    sub.add_parser("robots", help="list the robot names --robot accepts")


def _cmd_robots(args: argparse.Namespace) -> int:
    from ptc_ndof.robots import available_robots

    for name, text in available_robots().items():
        print(f"{name:<16} {text}")
    return 0


SWEEP_COLUMNS = ("status", "e_at_Tc", "ss_rms", "torque_tv", "wall_time")


def _parallel_args(p: argparse.ArgumentParser, seeds: int) -> None:
    p.add_argument("--seeds", type=int, default=seeds,
                   help=f"number of seeds per combination (default {seeds})")
    p.add_argument("--jobs", type=int, default=None, help="parallel workers (default: all cores)")
    p.add_argument("--backend", default="processes",
                   help="processes (joblib), serial, dask or ray")
    p.add_argument("--address", default=None,
                   help="Dask scheduler or Ray cluster address (default: a local cluster)")


def _sweep_progress(total: int, quiet: bool) -> tuple[Any, Any]:
    """(callback, bar): a tqdm bar of runs on an interactive terminal, else (None, None)."""
    import os

    if quiet or os.environ.get("CI") or not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=total, unit="run", dynamic_ncols=True)
    failed = [0]

    def update(done: int, total: int, row: dict[str, Any]) -> None:
        failed[0] += row["status"] != "complete"
        bar.update(1)
        if failed[0]:
            bar.set_postfix_str(f"{failed[0]} failed")

    return update, bar


def _sweep_table(table: Any) -> str:
    keys = ["run", *table.params, "seed", *SWEEP_COLUMNS]
    cells = [[_fmt(row.get(k)) for k in keys] for row in table.rows]
    widths = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(keys)]
    lines = ["  ".join(k.rjust(w) for k, w in zip(keys, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(cell, widths, strict=True)) for cell in cells]
    return "\n".join(lines)


def _add_sweep(sub: Any) -> None:
    p = sub.add_parser(
        "sweep", help="run every combination of parameter values × seeds, in parallel",
        description="--param NAME=V1,V2,... is a grid axis (repeatable): a Scenario field "
        "(Tc, duration, nominal_mass_scale, controller...), a controller parameter (k, eta_a) "
        "or a plant parameter (amplitude or plant.amplitude). A failed run is a row with its "
        "error, not the end of the sweep.")
    _scenario_args(p)
    _parallel_args(p, seeds=1)
    p.add_argument("--out", default=None, help="CSV file to write (.parquet needs pyarrow)")
    p.add_argument("--json", action="store_true", help="print the rows as one JSON array")


def _cmd_sweep(args: argparse.Namespace) -> int:
    from ptc_ndof.simulate import DivergenceGuard
    from ptc_ndof.sweep import expand_grid, sweep

    grid = {name: [_parse_value(v) for v in text.split(",") if v.strip()]
            for name, text in (_grid_item(item) for item in args.param)}
    base = _scenario(argparse.Namespace(**{**vars(args), "param": []}))
    first = getattr(args, "seed", 0)
    seeds = range(first, first + args.seeds)
    guard = DivergenceGuard(max_velocity=getattr(args, "max_velocity", 1e3),
                            max_error=getattr(args, "max_error", 1e2))
    callback, bar = _sweep_progress(len(expand_grid(grid)) * len(seeds), args.quiet)
    try:
        table = sweep(base, grid, seeds=seeds, backend=args.backend, n_jobs=args.jobs,
                      client=args.address, progress=callback, guard=guard)
    finally:
        if bar is not None:
            bar.close()
    if args.out:
        path = table.save(args.out)
    if args.json:
        print(json.dumps(table.to_records()))
        return 0
    print(_sweep_table(table))
    meta = table.meta
    print(f"{len(table)} runs, {len(table.failed)} failed, {meta['elapsed']:.1f} s "
          f"({meta['backend']}, {meta['n_jobs']} jobs)")
    if args.out:
        print(f"saved {path}")
    return 0


def _grid_item(item: str) -> tuple[str, str]:
    if "=" not in item:
        raise PtcError(f"--param expects NAME=V1,V2,..., got {item!r}")
    name, text = item.split("=", 1)
    return name.strip(), text


def _add_study(sub: Any) -> None:
    p = sub.add_parser("study", help="ready-made studies: tc, mismatch, disturbance (or all)",
                       description="Run a study on the paper's two-link case (PTC-RLC and "
                       "Baseline, sine reference) and write study_<name>.csv and .png.")
    p.add_argument("name", help="tc, mismatch, disturbance or all")
    p.add_argument("--out", default="studies", help="directory for the CSV and figure")
    p.add_argument("--duration", type=float, default=50.0, help="simulated time per run, s")
    p.add_argument("--controllers", default="ptc-rlc,baseline",
                   help="comma-separated controller names")
    p.add_argument("--values", default=None, help="comma-separated swept values (default: "
                   "the study's)")
    _parallel_args(p, seeds=3)
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _cmd_study(args: argparse.Namespace) -> int:
    from ptc_ndof.studies import STUDIES, get_study, run_study, summary_lines

    names = list(STUDIES) if args.name == "all" else [get_study(args.name).name]
    values = None if args.values is None else _parse_value(args.values + ",")
    if values is not None and (isinstance(values, str) or not values):
        raise PtcError(f"--values expects comma-separated numbers, got {args.values!r}")
    controllers = [c.strip() for c in args.controllers.split(",") if c.strip()]
    for name in names:
        callback, bar = _sweep_progress(
            len(controllers) * len(values or get_study(name).values) * args.seeds, args.quiet)
        try:
            output = run_study(name, args.out, duration=args.duration, seeds=range(args.seeds),
                               controllers=controllers, values=values, backend=args.backend,
                               n_jobs=args.jobs, client=args.address, progress=callback)
        finally:
            if bar is not None:
                bar.close()
        print(f"study {name}: {output.study.title}")
        print("\n".join(summary_lines(output)))
        print(f"saved {output.csv} and {output.figure} ({output.table.meta['elapsed']:.0f} s)")
    return 0


FIGURE_KEYS = ("ss_rms", "e_at_Tc", "overshoot", "torque_tv", "peak_torque")


def _add_figures(sub: Any) -> None:
    p = sub.add_parser("figures", help="regenerate the paper's Figures 3-10 as PNG files")
    p.add_argument("--out", default="figures", help="output directory (created)")
    p.add_argument("--robot", default="two-link",
                   help="two-link (the paper's arm), panda, or any robot spec")
    p.add_argument("--all", action="store_true", help="the two-link set and the Panda set")
    p.add_argument("--duration", type=float, default=50.0,
                   help="simulated time of each run, s (the Tc sweep runs at most 10 s)")
    p.add_argument("--dt", type=float, default=1e-3, help="control period, s")
    p.add_argument("--dpi", type=int, default=110, help="resolution of the PNG files")
    p.add_argument("--quiet", action="store_true", help="no progress bars")


def _cmd_figures(args: argparse.Namespace) -> int:
    from ptc_ndof import metrics
    from ptc_ndof.figures import generate

    robots = ("two-link", "panda") if args.all else (args.robot,)
    report = generate(args.out, robots=robots, duration=args.duration, dt=args.dt,
                      progress=False if args.quiet else None, dpi=args.dpi)
    for path in report.paths:
        print(f"wrote {path}")
    width = max((len(k) for k in report.results), default=3) + 2
    head = "run".ljust(width) + "".join(
        f"{k} [{UNITS.get(k, '')}]".rjust(22) for k in FIGURE_KEYS) + "  status"
    print(head)
    print("-" * len(head))
    for key, result in report.results.items():
        summary = metrics.summary(result)
        print(key.ljust(width) + "".join(_fmt(summary[k]).rjust(22) for k in FIGURE_KEYS)
              + f"  {result.meta.get('status', '?')}")
    if report.interrupted:
        print(f"ptc-ndof: interrupted: wrote {len(report.paths)} figures, skipped "
              f"{len(report.skipped)} ({', '.join(report.skipped)})", file=sys.stderr)
        return 130
    return 0


def _add_view(sub: Any) -> None:
    p = sub.add_parser("view", help="simulate and animate the run in meshcat (live, or a "
                       "self-contained HTML file with --html)")
    _scenario_args(p)
    p.set_defaults(duration=10.0)
    p.add_argument("--html", default=None, metavar="FILE",
                   help="write a self-contained HTML animation (plays offline) instead of "
                   "serving it live")
    p.add_argument("--fps", type=float, default=30.0, help="animation frames per second")
    p.add_argument("--load", default=None, metavar="RESULT.npz",
                   help="animate a result saved by run/compare --out instead of simulating")
    p.add_argument("--no-ghost", action="store_true",
                   help="do not draw the reference as a translucent ghost robot")
    p.add_argument("--hold", type=float, default=None, metavar="SECONDS",
                   help="live viewer: serve this long, then exit (default: until Enter on a "
                   "terminal; without one, the animation's length, at most 60 s)")
    p.add_argument("--zmq-url", default=None,
                   help="draw into a running meshcat-server (e.g. tcp://127.0.0.1:6000)")


def _cmd_view(args: argparse.Namespace) -> int:
    import time

    from ptc_ndof import viz
    from ptc_ndof.result import Result

    result = Result.load(args.load) if args.load else _run_reporting(_scenario(args), args)
    if result.meta.get("status") == "interrupted":
        print(f"interrupted: animating the partial run (0 … {result.t[-1]:.3g} s)",
              file=sys.stderr)
    if args.html:
        path = viz.save_html(result, args.html, fps=args.fps, ghost=not args.no_ghost)
        print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB, self-contained: open it in "
              "any browser, it plays offline)")
        return 0
    url = viz.show(result, fps=args.fps, ghost=not args.no_ghost, zmq_url=args.zmq_url,
                   loop=True)
    print(f"meshcat viewer: {url}", flush=True)
    if args.zmq_url:  # the external server keeps the scene
        return 0
    try:
        interactive = args.hold is None and sys.stdin is not None and sys.stdin.isatty()
        if interactive:
            print("open the URL in a browser; press Enter (or Ctrl-C) to stop", flush=True)
            input()
        else:
            span = float(result.t[-1] - result.t[0]) if result.t.size else 0.0
            hold = min(span, 60.0) if args.hold is None else max(args.hold, 0.0)
            if hold > 0:
                print(f"serving for {hold:g} s (--hold sets it; --html FILE writes a file "
                      "instead)", flush=True)
                time.sleep(hold)
    except (KeyboardInterrupt, EOFError):
        pass
    finally:
        viz.close_viewers()
    return 0


def _add_bench(sub: Any) -> None:
    from ptc_ndof.bench import add_step_arguments

    p = sub.add_parser("bench", help="time the control step and the simulation loop "
                       "(ratios to pin.rnea / pin.aba), or the DOF scaling with --scaling")
    add_step_arguments(p)
    p.add_argument("--scaling", action="store_true",
                   help="chain:n scaling study instead (log-log exponent, PNG + JSON)")
    p.add_argument("--n", default="2,4,8,16,32,64", help="chain sizes for --scaling")
    p.add_argument("--out", default="benchmarks/out", help="output directory for --scaling")


def _cmd_bench(args: argparse.Namespace) -> int:
    from ptc_ndof import bench

    def progress(step: str) -> None:
        print(f"... {step}", file=sys.stderr)

    if args.scaling:
        report = bench.scaling_report_from_args(args, progress=progress)
        text = bench.format_scaling_report(report)
    else:
        report = bench.step_report_from_args(args, progress=progress)
        text = bench.format_step_report(report)
    print(json.dumps(report, indent=1) if args.json else text)
    return 0


COMMANDS: list[tuple[Callable[[Any], None], Callable[[argparse.Namespace], int]]] = [
    (_add_run, _cmd_run),
    (_add_compare, _cmd_compare),
    (_add_robots, _cmd_robots),
    (_add_sweep, _cmd_sweep),
    (_add_study, _cmd_study),
    (_add_figures, _cmd_figures),
    (_add_view, _cmd_view),
    (_add_bench, _cmd_bench),
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = _Parser(
        prog="ptc-ndof", description="PTC-RLC robust-learning control on any URDF arm")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command")
    handlers: dict[str, Callable[[argparse.Namespace], int]] = {}
    for add, cmd in COMMANDS:
        before = set(sub.choices)
        add(sub)
        for name in set(sub.choices) - before:
            handlers[name] = cmd
    parser.set_defaults(_handlers=handlers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``ptc-ndof`` console script."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            args = parser.parse_args(["compare", *(argv or [])])
    except SystemExit as exc:  # --help (0) or a one-line usage error (2), already printed
        return exc.code if isinstance(exc.code, int) else 2
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return args._handlers[args.command](args)
    except (PtcError, OSError) as exc:
        if args.debug:
            raise
        print(f"ptc-ndof: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ptc-ndof: interrupted", file=sys.stderr)
        return 130


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: Any = None, line: str | None = None) -> None:
    """Warnings (e.g. ParameterWarning: χ ≤ 1) as one line on stderr."""
    text = " ".join(str(message).split())
    print(f"ptc-ndof: warning: {category.__name__}: {text}", file=sys.stderr)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text if isinstance(exc, PtcError) else f"{type(exc).__name__}: {text}"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
