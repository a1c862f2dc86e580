"""Result of a simulation: arrays over time plus metadata, saved to / loaded from ``.npz``."""

from __future__ import annotations

import difflib
import json
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.errors import MissingDependencyError, ResultFileError, ShapeError, UnknownJointError
from ptc_ndof.support.atomic import atomic_write

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ptc_ndof.model.robot import Robot

__all__ = ["ARRAYS", "FORMAT", "FORMATS", "JointSignals", "Result", "register_plotter"]

Plotter = Callable[..., Any]
_PLOTTER: list[Plotter] = []  # the viewer's plot_result, once registered


def register_plotter(plot: Plotter) -> None:
    """Make ``plot(result, path, *, ax, joints, signal)`` the function :meth:`Result.plot`
    calls (the viewer registers :func:`ptc_ndof.viz.plot_result` when it is imported, as
    ``import ptc_ndof`` does); the result never imports the viewer."""
    _PLOTTER[:] = [plot]


FORMAT = "ptc_ndof.Result/2"
"""The format :meth:`Result.save` writes; :meth:`Result.load` also reads :data:`FORMATS`."""
FORMATS = ("ptc_ndof.Result/1", FORMAT)
"""Formats :meth:`Result.load` reads. Format 1 stored the configuration as ``q`` and no
applied torque: loaded, its ``q_config`` is that array, ``q`` the angle q_ref ⊖ e1 and
``tau_applied`` the commanded torque (``meta["tau_applied_logged"]`` is False)."""
ARRAYS = (
    "t",
    "q",
    "v",
    "tau",
    "q_ref",
    "v_ref",
    "e1",
    "s",
    "l_hat",
    "J_hat",
    "bellman",
    "step_time",
    "tau_applied",
    "q_config",
)
_ARRAYS_1 = ARRAYS[:12]  # format 1


def _unset() -> np.ndarray:
    return np.zeros((0, 0))


@dataclass(repr=False)
class Result:
    """One closed-loop run, sampled at every control step.

    Every per-joint array has one column per joint, in the order of :attr:`joint_names`,
    and the same joint-angle coordinates (rad, or m for a prismatic joint) on every arm.

    Attributes:
        t: (T,) s, time of each control step.
        q: (T, n) rad, joint angles of the true arm at t (a continuous joint's angle counts
            its turns, so ``q`` and ``q_ref`` compare directly).
        v: (T, n) rad/s, joint velocities at t.
        tau: (T, n) N·m, torque commanded by the controller at t.
        q_ref: (T, n) rad, reference joint angles.
        v_ref: (T, n) rad/s, reference velocities.
        e1: (T, n) rad, position error q_ref ⊖ q as the controller measured it (with sensor
            noise on, q_ref - e1 is the measured angle, not ``q``).
        s: (T, n) sliding variable (zeros for controllers without one).
        l_hat: (T, n) rad/s², Actor estimate of the lumped uncertainty.
        J_hat: (T,) Critic estimate of the cost-to-go.
        bellman: (T, n) Critic Bellman residual per joint.
        step_time: (T,) s, wall time of each controller step.
        meta: Scenario, parameters, library version, seed, status ("complete", "diverged",
            "interrupted").
        tau_applied: (T, n) N·m, torque the joints received over [t, t + dt]: ``tau`` after
            the actuator delay and the saturation at the effort limits (default: ``tau``).
        q_config: (T, nq) Pinocchio configuration of the true arm at t (a continuous joint
            is (cos θ, sin θ); what meshcat animates). Default: ``q``.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    q_ref: np.ndarray
    v_ref: np.ndarray
    e1: np.ndarray
    s: np.ndarray
    l_hat: np.ndarray
    J_hat: np.ndarray
    bellman: np.ndarray
    step_time: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)
    tau_applied: np.ndarray = field(default_factory=_unset)
    q_config: np.ndarray = field(default_factory=_unset)

    def __post_init__(self) -> None:
        if self.tau_applied.shape == (0, 0):
            self.tau_applied = self.tau
        if self.q_config.shape == (0, 0):
            self.q_config = self.q

    @classmethod
    def from_logs(
        cls,
        *,
        t: np.ndarray,
        q_config: np.ndarray,
        v: np.ndarray,
        tau: np.ndarray,
        tau_applied: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        e1: np.ndarray,
        s: np.ndarray,
        l_hat: np.ndarray,
        bellman: np.ndarray,
        J_hat: np.ndarray,
        step_time: np.ndarray,
        meta: dict[str, Any],
        robot: Robot | None = None,
    ) -> Result:
        """The Result of a run's logged arrays (the one place a run's Result is made).

        ``q_config`` is the logged configuration; ``q`` is computed from it with
        ``robot.q_to_angles`` near ``q_ref`` (on an arm whose nq == nv, ``q`` is
        ``q_config`` itself and ``robot`` may be None).

        Raises:
            ShapeError: ``q_config`` is not (T, n) and no robot converts it.
        """
        if q_config.shape == v.shape:
            q = q_config
        elif robot is not None:
            q = robot.q_to_angles(q_config, near=q_ref)
        else:
            raise ShapeError(
                f"q_config has shape {q_config.shape} but v {v.shape}: give the robot "
                "that converts its configurations to joint angles"
            )
        return cls(
            t=t,
            q=q,
            v=v,
            tau=tau,
            q_ref=q_ref,
            v_ref=v_ref,
            e1=e1,
            s=s,
            l_hat=l_hat,
            J_hat=J_hat,
            bellman=bellman,
            step_time=step_time,
            meta=meta,
            tau_applied=tau_applied,
            q_config=q_config,
        )

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.tau.shape[1])

    @property
    def dt(self) -> float:
        """s, control period."""
        return float(self.meta.get("dt", self.t[1] - self.t[0] if self.t.size > 1 else 0.0))

    @property
    def sample_dt(self) -> float:
        """s, time between logged samples: dt × ``meta["log_every"]`` (= dt unless the run kept
        every k-th step only, ``Scenario(log_every=k)``)."""
        return self.dt * int(self.meta.get("log_every", 1))

    @property
    def error_norm(self) -> np.ndarray:
        """(T,) rad, ‖e1(t)‖."""
        return np.linalg.norm(self.e1, axis=1)

    @property
    def joint_names(self) -> list[str]:
        """The URDF names of the joints, in column order (``meta["joint_names"]``), else
        joint_1 … joint_n."""
        names = [str(x) for x in self.meta.get("joint_names") or []]
        return names if len(names) == self.n else [f"joint_{j + 1}" for j in range(self.n)]

    def joint_index(self, joint: str | int) -> int:
        """The column of ``joint``: a name of :attr:`joint_names` or an index (negative
        counts from the end).

        Raises:
            UnknownJointError: no joint of that name or index (the message lists them).
        """
        names = self.joint_names
        if isinstance(joint, (int, np.integer)) and not isinstance(joint, bool):
            if -self.n <= int(joint) < self.n:
                return int(joint) % self.n
        elif isinstance(joint, str) and joint in names:
            return names.index(joint)
        close = difflib.get_close_matches(str(joint), names, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise UnknownJointError(
            f"no joint {joint!r} in this result; {hint}its joints are {', '.join(names)} "
            f"(or an index 0 … {self.n - 1})"
        )

    def __len__(self) -> int:
        """Number of logged samples T (rows of every array)."""
        return int(self.t.shape[0])

    def __getitem__(self, joint: str) -> JointSignals:
        """The signals of one joint by its URDF name: ``result["panda_joint1"].q`` (T,)."""
        if not isinstance(joint, str):
            raise TypeError(
                f"index a Result by joint name (one of {', '.join(self.joint_names)}), got "
                f"{joint!r}; for column j use result.q[:, j] or result[result.joint_names[j]]"
            )
        j = self.joint_index(joint)
        return JointSignals(
            name=self.joint_names[j],
            index=j,
            t=self.t,
            **{name: getattr(self, name)[:, j] for name in JOINT_SIGNALS},
        )

    __iter__ = None  # len() counts samples, [] takes joint names: no ambiguous iteration

    def __repr__(self) -> str:
        """One line: controller, robot, reference, steps, time span, status, final ‖e1‖."""
        from ptc_ndof.simulation.result_frames import summary_line

        return summary_line(self)

    def to_pandas(self, wide: bool = False) -> pd.DataFrame:
        """A ``pandas.DataFrame`` (needs pandas): long format by default, one row per
        (t, joint) with the URDF joint names; ``wide=True``: one row per t, columns
        (quantity, joint). See :func:`ptc_ndof.simulation.result_frames.to_pandas`."""
        from ptc_ndof.simulation.result_frames import to_pandas

        return to_pandas(self, wide=wide)

    def to_xarray(self) -> xr.Dataset:
        """``xarray.Dataset`` on dimensions (t, joint) with units (needs xarray); see
        :func:`ptc_ndof.simulation.result_frames.to_xarray`."""
        from ptc_ndof.simulation.result_frames import to_xarray

        return to_xarray(self)

    def truncated(self, steps: int) -> Result:
        """The first ``steps`` samples (used for partial results)."""
        kw = {name: getattr(self, name)[:steps] for name in ARRAYS}
        return Result(**kw, meta=dict(self.meta))

    def save(self, path: str | Path) -> Path:
        """Write an ``.npz`` file (arrays + JSON metadata) atomically; returns the path.

        The file is written beside ``path`` and moved over it when complete (see
        :mod:`ptc_ndof.atomic`): a failure or Ctrl-C leaves the previous file intact.
        ``q_config`` is stored only where it differs from ``q`` (continuous joints).

        Raises:
            OutputError: The file cannot be written (full disk, read-only folder...).
        """
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        arrays = {name: getattr(self, name) for name in ARRAYS}
        if self.q_config is self.q or (
            self.q_config.shape == self.q.shape and np.array_equal(self.q_config, self.q)
        ):
            del arrays["q_config"]
        meta = np.array(json.dumps(self.meta, default=_json_default))
        return atomic_write(
            path,
            lambda tmp: np.savez_compressed(
                tmp, __format__=np.array(FORMAT), __meta__=meta, **arrays
            ),
            kind="result",
        )

    @classmethod
    def load(cls, path: str | Path) -> Result:
        """Read a file written by :meth:`save` (any of :data:`FORMATS`); ResultFileError if
        truncated or foreign."""
        path = Path(path)
        if not path.is_file():
            raise ResultFileError(f"no result file at {str(path)!r}")
        from ptc_ndof.simulation.result_checks import check_archive, check_contents, upgrade

        check_archive(path)  # declared sizes first: a zip bomb is refused unread
        try:
            with np.load(path, allow_pickle=False) as data:
                version = str(data["__format__"]) if "__format__" in data.files else None
                if version not in FORMATS:
                    raise ResultFileError(
                        f"{str(path)!r} is not a ptc_ndof result (expected format {FORMAT}); "
                        "was it written by Result.save()?"
                    )
                names = _ARRAYS_1 if version == FORMATS[0] else ARRAYS[:-1]
                missing = [name for name in names if name not in data.files]
                if missing:
                    raise ResultFileError(f"{str(path)!r} lacks arrays {missing}")
                arrays = {name: data[name] for name in ARRAYS if name in data.files}
                meta = json.loads(str(data["__meta__"]))
        except ResultFileError:
            raise
        except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as exc:
            raise ResultFileError(
                f"cannot read {str(path)!r} ({type(exc).__name__}: {exc}); the file is truncated "
                "or not an npz written by Result.save()"
            ) from exc
        check_contents(path, arrays, meta, configuration_q=version == FORMATS[0])
        if version == FORMATS[0]:
            arrays, meta = upgrade(arrays, meta)
        return cls(**arrays, meta=meta)

    def plot(
        self,
        path: str | Path | None = None,
        *,
        ax: Axes | None = None,
        joints: Sequence[str | int] | None = None,
        signal: str = "q",
    ) -> Figure:
        """Draw the run and return the figure (needs matplotlib; the plotter is
        :func:`ptc_ndof.viz.plot_result`, registered by ``import ptc_ndof``).

        Args:
            path: Save the figure there when given.
            ax: Draw ``signal`` of ``joints`` into these axes (overlay several runs by
                calling ``plot(ax=...)`` on each); None: the quick-look figure (tracking
                per joint, ‖e1‖, applied and commanded torque).
            joints: Joint names (or indices) to draw; None: all.
            signal: With ``ax``: "q" (with the reference), "e1", "v", "tau" or
                "tau_applied".
        """
        if not _PLOTTER:
            raise MissingDependencyError(
                "no plotter is registered; import ptc_ndof.viz (import ptc_ndof does) first"
            )
        fig: Figure = _PLOTTER[0](self, path, ax=ax, joints=joints, signal=signal)
        return fig

    def equals(self, other: Result) -> bool:
        """Bit-identical arrays (timings excluded) and identical metadata."""
        same = all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name))
            for f in fields(self)
            if f.name not in ("meta", "step_time")
        )
        return same and json.dumps(self.meta, default=_json_default, sort_keys=True) == json.dumps(
            other.meta, default=_json_default, sort_keys=True
        )


JOINT_SIGNALS = ("q", "q_ref", "v", "v_ref", "e1", "tau", "tau_applied", "s", "l_hat", "bellman")
"""The per-joint arrays of a Result, as :class:`JointSignals` holds them."""


@dataclass(frozen=True, repr=False)
class JointSignals:
    """The signals of one joint of a :class:`Result` (``result["elbow"]``), each (T,), in the
    units of the Result's attributes of the same names."""

    name: str
    index: int
    t: np.ndarray
    q: np.ndarray
    q_ref: np.ndarray
    v: np.ndarray
    v_ref: np.ndarray
    e1: np.ndarray
    tau: np.ndarray
    tau_applied: np.ndarray
    s: np.ndarray
    l_hat: np.ndarray
    bellman: np.ndarray

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def __repr__(self) -> str:
        return f"JointSignals({self.name!r}, column {self.index}, {len(self)} samples)"


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return repr(obj)
