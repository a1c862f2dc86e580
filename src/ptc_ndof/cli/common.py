"""What every subcommand shares: the parser class, the scenario options, parsing and tables.

The defaults shown by ``--help`` are read from the dataclasses that own them
(:class:`~ptc_ndof.scenario.Scenario`, :class:`~ptc_ndof.simulation.loop.DivergenceGuard`) and from
the signatures of the library functions a subcommand calls, so they are written once.
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import math
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ptc_ndof.controllers import CONTROLLERS
from ptc_ndof.errors import (
    DisturbanceError,
    ParameterError,
    PtcError,
    SimulationDiverged,
    TrajectoryError,
)
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.simulation.metrics import METRICS
from ptc_ndof.simulation.metrics import UNITS as METRIC_UNITS
from ptc_ndof.simulation.references import REFERENCES

JSON_KEYS = tuple(METRICS)
"""The metrics of ``run --json`` and ``compare --json``: every row of the table."""
UNITS = METRIC_UNITS


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``(default: X)`` after every option that has a default (not after flags or None)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        default = action.default
        if (
            default is None
            or default is False
            or default == []
            or not action.help
            or "%(default)" in action.help
        ):
            return action.help
        return super()._get_help_string(action)


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``ptc-ndof run: error: <what> (see ptc-ndof run --help)``
    and the defaults in ``--help``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> Any:  # argparse's signature is NoReturn
        message = " ".join(message[:2000].split())
        if len(message) > 400:  # an option's value quoted whole: keep its start and end
            message = message[:300] + " … " + message[-80:]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def default_of(fn: Callable[..., Any], name: str) -> Any:
    """The default of parameter ``name`` in the signature of ``fn`` (one source of truth)."""
    return inspect.signature(fn).parameters[name].default


def parse_value(text: str) -> Any:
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


def split_names(text: str) -> list[str]:
    """'ptc-rlc, baseline' → ['ptc-rlc', 'baseline']."""
    return [c.strip() for c in text.split(",") if c.strip()]


def scenario_args(p: argparse.ArgumentParser, *, controller: bool = True) -> None:
    """The options that build a :class:`~ptc_ndof.scenario.Scenario` and its guard."""
    p.add_argument(
        "--robot",
        default=Scenario.robot,
        help="shipped name, example-robot-data name, chain:N or a URDF path",
    )
    p.add_argument(
        "--lock",
        default=None,
        help="comma-separated joints to lock (default: "
        "the robot's, e.g. the Panda's fingers); '' locks nothing",
    )
    p.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="folder where the URDF's package:// mesh URIs are resolved "
        "(repeatable; default: the URDF's folder)",
    )
    if controller:
        p.add_argument("--controller", default=Scenario.controller, help=", ".join(CONTROLLERS))
    p.add_argument(
        "--reference",
        default=Scenario.reference,
        help=f"{', '.join(REFERENCES)}, "
        "or FILE.py:NAME / MODULE:NAME, a callable f(t) -> (q_ref, v_ref, a_ref)",
    )
    p.add_argument(
        "--q0",
        default=None,
        help="initial joint angles, comma-separated, rad (default: the robot's)",
    )
    p.add_argument(
        "--v0",
        default=None,
        help="initial joint velocities, comma-separated, rad/s (default: zeros)",
    )
    p.add_argument("--duration", type=float, default=Scenario.duration, help="simulated time, s")
    p.add_argument("--dt", type=float, default=Scenario.dt, help="control period, s")
    p.add_argument("--Tc", type=float, default=Scenario.Tc, help="predefined convergence time, s")
    p.add_argument(
        "--mass-scale",
        type=float,
        default=Scenario.nominal_mass_scale,
        help="nominal masses = this × true masses",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="controller parameter override, e.g. --param k=20 (repeatable)",
    )
    p.add_argument(
        "--plant",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="true-plant option (PlantParams field), e.g. --plant noise_q=1e-3, "
        "--plant delay_steps=2, --plant velocity_cutoff=50, --plant torque_limit=20",
    )
    p.add_argument(
        "--true-robot",
        default=None,
        metavar="SPEC",
        help="the true arm, if not --robot (same joints; e.g. the identified URDF "
        "against the CAD one): the controller keeps --robot's model",
    )
    p.add_argument(
        "--disturbance",
        default=None,
        metavar="FILE.py:NAME",
        help="your own disturbance f(t, q, v) -> (nv,) N·m added to the plant's "
        "(FILE.py:NAME or MODULE:NAME)",
    )
    p.add_argument("--seed", type=int, default=Scenario.seed, help="seed of the sensor noise")
    guard_args(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--log-every",
        type=int,
        default=Scenario.log_every,
        metavar="K",
        help="keep every K-th control step in the result (less memory)",
    )
    max_memory_arg(p)


def guard_args(p: argparse.ArgumentParser) -> None:
    """``--max-velocity`` / ``--max-error``: the divergence guard, defaults from the dataclass."""
    p.add_argument(
        "--max-velocity",
        type=float,
        default=DivergenceGuard.max_velocity,
        help="divergence guard: stop a run when any |v| exceeds this, rad/s",
    )
    p.add_argument(
        "--max-error",
        type=float,
        default=DivergenceGuard.max_error,
        help="divergence guard: stop a run when any |e1| exceeds this, rad",
    )


def time_limit_arg(p: argparse.ArgumentParser, what: str = "run") -> None:
    """``--time-limit SECONDS``: the wall-clock limit of each run of a sweep, tune, benchmark."""
    p.add_argument(
        "--time-limit",
        type=float,
        default=None,
        metavar="SECONDS",
        help=f"wall-clock limit of each {what}: one still busy then (a hung --disturbance or "
        "--reference) is a failed row naming it (default: $PTC_NDOF_RUN_TIME_LIMIT or 1800)",
    )


def max_memory_arg(p: argparse.ArgumentParser) -> None:
    """``--max-memory SIZE``: the memory limit (sets PTC_NDOF_MAX_MEMORY, see ptc_ndof.limits)."""
    p.add_argument(
        "--max-memory",
        default=None,
        metavar="SIZE",
        help="refuse runs, views and figures needing more memory than this, e.g. "
        "16G (default: $PTC_NDOF_MAX_MEMORY or 4G)",
    )


@contextlib.contextmanager
def max_memory(args: argparse.Namespace) -> Iterator[None]:
    """Export ``--max-memory`` as PTC_NDOF_MAX_MEMORY (seen by this process and its workers)
    while a command runs; the previous value is restored after."""
    from ptc_ndof.support.limits import MEMORY_ENV, parse_size

    value, before = getattr(args, "max_memory", None), os.environ.get(MEMORY_ENV)
    if value is not None:
        parse_size(value, "--max-memory")
        os.environ[MEMORY_ENV] = str(value)
    try:
        yield
    finally:
        if value is not None:
            if before is None:
                os.environ.pop(MEMORY_ENV, None)
            else:
                os.environ[MEMORY_ENV] = before


def params(items: list[str], flag: str = "--param") -> dict[str, Any]:
    """['k=20', 'eps=0.1'] → {'k': 20.0, 'eps': 0.1}."""
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise PtcError(f"{flag} expects NAME=VALUE, got {item!r}")
        name, value = item.split("=", 1)
        out[name.strip()] = parse_value(value)
    return out


def scenario(args: argparse.Namespace, controller: str | None = None) -> Scenario:
    """The Scenario the options describe (``controller`` overrides ``--controller``)."""
    lock = None if args.lock is None else tuple(j for j in args.lock.split(",") if j)
    return Scenario(
        robot=robot_arg(args),
        controller=controller or args.controller,
        reference=reference(args.reference),
        duration=args.duration,
        dt=args.dt,
        Tc=args.Tc,
        nominal_mass_scale=args.mass_scale,
        controller_params=params(args.param),
        lock=lock,
        plant=params(args.plant, "--plant") or None,
        seed=args.seed,
        q0=numbers("--q0", args.q0),
        v0=numbers("--v0", args.v0),
        true_robot=args.true_robot,
        disturbance=disturbance(args.disturbance),
        log_every=getattr(args, "log_every", 1),
    )


def robot_arg(args: argparse.Namespace) -> Any:
    """``--robot`` as given, or loaded with ``--package-dir`` (the Scenario then locks
    ``--lock`` on it; without ``--lock`` the robot's default locks are applied here)."""
    dirs = getattr(args, "package_dir", None)
    if not dirs:
        return args.robot
    from ptc_ndof.model.loading import load_robot

    for folder in dirs:
        if not Path(folder).is_dir():
            raise ParameterError(
                f"--package-dir {folder!r} is not a folder; give the folder "
                "that package:// mesh URIs are relative to"
            )
    return load_robot(args.robot, lock=None if args.lock is None else [], package_dirs=dirs)


def guard(args: argparse.Namespace) -> DivergenceGuard:
    """The DivergenceGuard of ``--max-velocity`` / ``--max-error``."""
    return DivergenceGuard(max_velocity=args.max_velocity, max_error=args.max_error)


def numbers(flag: str, text: str | None) -> tuple[float, ...] | None:
    """'0.5,0.5' → (0.5, 0.5); None stays None (the scenario's default)."""
    if text is None:
        return None
    try:
        return tuple(float(x) for x in text.split(","))
    except ValueError:
        raise ParameterError(f"{flag} expects comma-separated numbers, got {text!r}") from None


def reference(text: str) -> Any:
    """A reference name, or the callable named by FILE.py:NAME or MODULE:NAME."""
    if text in REFERENCES or ":" not in text:
        return text  # Scenario reports unknown names with the list of known ones
    return load_callable(text, "reference", "f(t) -> (q_ref, v_ref, a_ref)", TrajectoryError)


def disturbance(text: str | None) -> Any:
    """The callable f(t, q, v) named by ``--disturbance FILE.py:NAME`` (or MODULE:NAME)."""
    if text is None:
        return None
    if ":" not in text:
        raise DisturbanceError(f"--disturbance expects FILE.py:NAME or MODULE:NAME, got {text!r}")
    return load_callable(text, "disturbance", "f(t, q, v) -> (nv,) N·m", DisturbanceError)


def load_callable(text: str, what: str, signature: str, error: type[PtcError]) -> Any:
    """The callable named by FILE.py:NAME or MODULE:NAME; ``error`` says why not."""
    where, _, name = text.rpartition(":")
    try:
        fn = getattr(_load_module(where, what), name)
    except (Exception, SystemExit) as exc:  # the module's code may call sys.exit()
        raise error(
            f"cannot load the {what} {text!r} ({type(exc).__name__}: {exc}); give "
            f"FILE.py:NAME or MODULE:NAME of a callable {signature}"
        ) from exc
    if not callable(fn):
        raise error(f"the {what} {text!r} is not callable; give a callable {signature}")
    return fn


def _load_module(where: str, what: str = "reference") -> Any:
    import importlib
    import importlib.util

    if not where.endswith(".py"):
        return importlib.import_module(where)
    spec = importlib.util.spec_from_file_location(f"_ptc_ndof_{what}", where)
    if spec is None or spec.loader is None or not Path(where).is_file():
        raise FileNotFoundError(f"no file {where!r}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_reporting(scn: Scenario, args: argparse.Namespace) -> Any:
    """Run with a progress bar unless --quiet; a divergence is reported, partial saved."""
    try:
        return scn.run(progress=None if not args.quiet else False, guard=guard(args))
    except SimulationDiverged as exc:
        out = getattr(args, "out", None)
        if out and exc.result is not None:
            try:
                path = exc.result.save(partial_path(out, scn.controller))
            except PtcError as save_error:
                raise PtcError(f"{exc} (the partial result was not saved: {save_error})") from exc
            raise PtcError(f"{exc} (partial result saved to {path})") from exc
        raise


def partial_path(out: str | Path, controller: str) -> Path:
    """Where a diverged or interrupted run is saved: ``OUT/<controller>_partial.npz``."""
    return Path(out) / f"{controller}_partial.npz"


def fmt(value: Any) -> str:
    """A number for a table cell: 3 significant digits, exponent below 1e-3."""
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return f"{value:.3g}" if abs(value) >= 1e-3 or value == 0 else f"{value:.2e}"
    return str(value)


def table(rows: dict[str, dict[str, Any]], notes: dict[str, dict[str, str]] | None = None) -> str:
    """Metric rows × one column per run, each row with its unit ("-": a ratio or a flag);
    ``notes`` ({run: {metric: why it is nan}}) are printed below, one line each."""
    names = list(rows)
    keys = list(next(iter(rows.values())))
    width = max(len(k) + len(UNITS.get(k, "-")) + 3 for k in keys)
    head = "metric".ljust(width) + "".join(n.rjust(14) for n in names)
    lines = [head, "-" * len(head)]
    for key in keys:
        label = (key if key == "status" else f"{key} [{UNITS.get(key, '-')}]").ljust(width)
        lines.append(label + "".join(fmt(rows[n][key]).rjust(14) for n in names))
    for name, why in (notes or {}).items():
        who = f" ({name})" if len(names) > 1 else ""
        lines += [f"{key} = nan{who}: {text}" for key, text in why.items()]
    return "\n".join(lines)


def json_number(value: Any) -> Any:
    """inf / nan → None (JSON has no such numbers)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
