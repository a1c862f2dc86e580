"""Result of a simulation: arrays over time plus metadata, saved to / loaded from ``.npz``."""

from __future__ import annotations

import json
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from ptc_ndof.errors import MissingDependencyError, ResultFileError
from ptc_ndof.support.atomic import atomic_write

__all__ = ["ARRAYS", "FORMAT", "Result", "register_plotter"]

Plotter = Callable[..., Any]
_PLOTTER: list[Plotter] = []  # the viewer's plot_result, once registered


def register_plotter(plot: Plotter) -> None:
    """Make ``plot(result, path)`` the function :meth:`Result.plot` calls (the viewer
    registers :func:`ptc_ndof.viz.plot_result` when it is imported, as ``import ptc_ndof``
    does); the result never imports the viewer."""
    _PLOTTER[:] = [plot]


FORMAT = "ptc_ndof.Result/1"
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
)


@dataclass(repr=False)
class Result:
    """One closed-loop run, sampled at every control step.

    Attributes:
        t: (T,) s, time of each control step.
        q: (T, nq) measured configuration at t.
        v: (T, nv) rad/s, joint velocities at t.
        tau: (T, nv) N·m, commanded torque.
        q_ref: (T, nv) rad, reference joint angles.
        v_ref: (T, nv) rad/s, reference velocities.
        e1: (T, nv) rad, position error q_ref ⊖ q.
        s: (T, nv) sliding variable (zeros for controllers without one).
        l_hat: (T, nv) rad/s², Actor estimate of the lumped uncertainty.
        J_hat: (T,) Critic estimate of the cost-to-go.
        bellman: (T, nv) Critic Bellman residual per joint.
        step_time: (T,) s, wall time of each controller step.
        meta: Scenario, parameters, library version, seed, status ("complete", "diverged",
            "interrupted").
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

    def __repr__(self) -> str:
        """One line: controller, robot, reference, steps, time span, status, final ‖e1‖."""
        from ptc_ndof.simulation.result_frames import summary_line

        return summary_line(self)

    def to_pandas(self) -> Any:
        """Long-format ``pandas.DataFrame``, one row per (t, joint) with the URDF joint names
        (needs pandas); see :func:`ptc_ndof.simulation.result_frames.to_pandas`."""
        from ptc_ndof.simulation.result_frames import to_pandas

        return to_pandas(self)

    def to_xarray(self) -> Any:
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

        Raises:
            OutputError: The file cannot be written (full disk, read-only folder...).
        """
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        arrays = {name: getattr(self, name) for name in ARRAYS}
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
        """Read a file written by :meth:`save`; ResultFileError if truncated or foreign."""
        path = Path(path)
        if not path.is_file():
            raise ResultFileError(f"no result file at {str(path)!r}")
        from ptc_ndof.simulation.result_checks import check_archive, check_contents

        check_archive(path)  # declared sizes first: a zip bomb is refused unread
        try:
            with np.load(path, allow_pickle=False) as data:
                if "__format__" not in data.files or str(data["__format__"]) != FORMAT:
                    raise ResultFileError(
                        f"{str(path)!r} is not a ptc_ndof result (expected format {FORMAT}); "
                        "was it written by Result.save()?"
                    )
                missing = [name for name in ARRAYS if name not in data.files]
                if missing:
                    raise ResultFileError(f"{str(path)!r} lacks arrays {missing}")
                arrays = {name: data[name] for name in ARRAYS}
                meta = json.loads(str(data["__meta__"]))
        except ResultFileError:
            raise
        except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as exc:
            raise ResultFileError(
                f"cannot read {str(path)!r} ({type(exc).__name__}: {exc}); the file is truncated "
                "or not an npz written by Result.save()"
            ) from exc
        check_contents(path, arrays, meta)
        return cls(**arrays, meta=meta)

    def plot(self, path: str | Path | None = None) -> Any:
        """Quick look: tracking, error norm and torque (needs matplotlib; the plotter is
        :func:`ptc_ndof.viz.plot_result`, registered by ``import ptc_ndof``)."""
        if not _PLOTTER:
            raise MissingDependencyError(
                "no plotter is registered; import ptc_ndof.viz (import ptc_ndof does) first"
            )
        return _PLOTTER[0](self, path)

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


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return repr(obj)
