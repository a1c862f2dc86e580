"""Controller interface, the nominal-model torque map, and parameter validation helpers."""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import asdict, fields
from typing import Any, ClassVar, Protocol

import numpy as np
import pinocchio as pin

from ptc_ndof.controllers.guarded import generic_step
from ptc_ndof.controllers.kernels.layout import Diag
from ptc_ndof.errors import ParameterError
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.validation import per_joint, positive_scalar

__all__ = [
    "DIAGNOSTICS",
    "Controller",
    "Diag",
    "NominalModel",
    "SteppedController",
    "Stepper",
    "check_backend",
    "make_params",
    "per_joint",
    "positive_scalar",
]


class NominalModel:
    """The controller's model: τ = M0(q) u + C0(q, v) v + G0(q) = rnea0(q, v, u), O(n).

    Never forms M0 in the control step: one ``pin.rnea`` call maps a desired acceleration u
    to a torque.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.euclidean = robot.is_euclidean

    def torque(self, q: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """rnea0(q, v, u)."""
        return pin.rnea(self.model, self.data, q, v, u)

    def position_error(self, q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        """e1 = q_ref ⊖ q in velocity space (plain difference for revolute/prismatic arms)."""
        if self.euclidean:
            return q_ref - q
        return pin.difference(self.model, q, q_ref)


DIAGNOSTICS = tuple(row.name.lower() for row in Diag)
"""Names of the rows of ``Controller.diagnostics``: ("e1", "s", "l_hat", "bellman")."""


class _DiagnosticRow:
    """One row of ``Controller.diagnostics`` as an attribute; assigning copies into the row."""

    def __init__(self, row: int, doc: str) -> None:
        self.row = row
        self.__doc__ = doc

    def __get__(self, obj: Any, owner: Any = None) -> Any:
        return self if obj is None else obj.diagnostics[self.row]

    def __set__(self, obj: Any, value: Any) -> None:
        obj.diagnostics[self.row] = value


class Controller(ABC):
    """A joint-space tracking controller built once for a nominal robot.

    After each :meth:`step` the diagnostics ``e1``, ``s``, ``l_hat`` (n,), ``J_hat`` (float)
    and ``bellman`` (n,) describe that step (zeros where a controller has no such quantity).
    ``e1``, ``s``, ``l_hat`` and ``bellman`` are the rows of one (len(Diag), n) array
    ``diagnostics`` (the simulation loop logs it in one copy); assigning to them writes into
    that row.

    A subclass implements its law as ``step``; the class statement moves it to
    ``step_unchecked`` and puts :meth:`step` (the checked entry point,
    :mod:`ptc_ndof.controllers.contract`, :mod:`ptc_ndof.controllers.guarded`) in front.
    :func:`~ptc_ndof.simulation.loop.simulate` calls ``step_unchecked``: it builds every input
    itself, so the hot loop pays no checks. A subclass whose run state lives outside
    ``diagnostics`` overrides :meth:`snapshot`, :meth:`restore` and :meth:`state_finite`, so
    that a refused :meth:`step` leaves that state as it was too.
    """

    name: ClassVar[str] = ""
    label: ClassVar[str] = ""
    """Display name in figures and tables (default: ``name``)."""
    colour: ClassVar[str | None] = None
    """Matplotlib colour of this law in every figure (:mod:`ptc_ndof.viz.palette`); None:
    a spare colour picked by the palette."""
    Params: ClassVar[type]
    defaults: ClassVar[Mapping[str, Any]] = {}
    """Parameter values :meth:`build` applies before the caller's overrides (a registry entry
    that is another law's special case, e.g. Baseline = PTC-RLC with ``actor=False``)."""
    J_hat: float = 0.0
    """Critic estimate Ĵ of the last step (0 for laws without a Critic)."""
    # Traits: ask the class, never its name. Adding a controller sets these in its own file.
    takes_Tc: ClassVar[bool] = False
    """The law has a predefined convergence time (a ``Tc`` parameter the Scenario fills in)."""
    has_sliding_surface: ClassVar[bool] = False
    """The law has a sliding variable s (the ``s`` diagnostic is meaningful)."""
    uses_reaching_law: ClassVar[bool] = False
    """The robust term is Lemma 1's reaching law (gains k, lam, mu, eps): ``certify`` and
    ``suggest_gains`` apply."""
    e1 = _DiagnosticRow(Diag.E1, "(n,) rad, position error q_ref ⊖ q of the last step.")
    s = _DiagnosticRow(Diag.S, "(n,) sliding variable of the last step.")
    l_hat = _DiagnosticRow(Diag.L_HAT, "(n,) rad/s², Actor estimate l̂ of the last step.")
    bellman = _DiagnosticRow(Diag.BELLMAN, "(n,) Critic Bellman residual of the last step.")

    _t_last: float | None = None
    """t of the last checked :meth:`step` (None: a fresh run, any t is accepted)."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        law = cls.__dict__.get("step")
        if law is not None and law is not Controller.step:
            cls.step_unchecked = law  # type: ignore[method-assign]
            cls.step = Controller.step  # type: ignore[method-assign]

    def __init__(self, robot: Robot, params: Any) -> None:
        self.robot = robot
        self.params = params
        self.n = robot.nv
        self.nominal = NominalModel(robot)
        self.diagnostics = np.zeros((len(Diag), self.n))
        self._sizes = (robot.nq, robot.nv, robot.nq, robot.nv, robot.nv)
        self._lock = threading.Lock()
        # the checked step, an instance attribute (a class attribute of the same name would
        # keep CPython from specialising the look-up in step: ≈ 0.1 µs a call)
        self._checked = self._generic_checked

    @classmethod
    def build(cls, robot: Robot, params: Any = None, **overrides: Any) -> Controller:
        """Validate ``params`` (a Params instance, or :attr:`defaults` + keyword overrides)
        and build; :attr:`defaults` also override the fields of a given ``params``."""
        overrides = {**cls.defaults, **overrides}
        if params is None:
            params = make_params(cls.Params, overrides)
        elif overrides:
            params = make_params(cls.Params, {**asdict(params), **overrides})
        return cls(robot, params)

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        """Torque τ (n,) N·m for the measured state (q, v) and the reference at time t.

        The contract (:mod:`ptc_ndof.controllers.contract`): t in s, advancing by
        ``params.dt`` from call to call (any t on the first call after construction or
        :meth:`reset`); q, q_ref (nq,), v, v_ref (nv,) rad/s, a_ref (nv,) rad/s², numpy
        float arrays, finite and within ±1e9.

        Thread safety: calls from several threads are serialised (a call that finds another
        one on this controller in progress waits for it: the controller's lock, or for a
        compiled law the claim its kernel takes), so each t is accepted once (a second call
        with the same t is refused as a repeated t, whichever thread makes it) and the torque
        of an accepted call is the one a single thread would get. ``step_unchecked`` neither
        waits nor checks: one thread at a time.

        Raises:
            ControllerInputError: a wrong type, shape or dtype, NaN/inf or a magnitude above
                1e9, a t off the control grid, or a law that overflows at these inputs (a
                NaN/inf torque or state); the controller's state is left as it was.
        """
        return self._checked(t, q, v, q_ref, v_ref, a_ref)

    def _generic_checked(
        self, t: Any, q: Any, v: Any, q_ref: Any, v_ref: Any, a_ref: Any
    ) -> np.ndarray:
        """The generic checked step (a compiled stepper's fused step replaces it as the
        instance's ``_checked``, :mod:`ptc_ndof.controllers.guarded`)."""
        with self._lock:
            return generic_step(self, t, (q, v, q_ref, v_ref, a_ref))

    def snapshot(self) -> Any:
        """A copy of the run state (here: the diagnostics), for :meth:`restore`."""
        return self.diagnostics.copy()

    def restore(self, saved: Any) -> None:
        """Put back the run state :meth:`snapshot` copied (a refused step)."""
        self.diagnostics[...] = saved

    def state_finite(self) -> bool:
        """The run state beyond the diagnostics is finite (here: nothing to check)."""
        return True

    @abstractmethod
    def step_unchecked(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        """The law itself (a subclass's ``step``), without the checks of :meth:`step`."""

    def reset(self) -> None:
        """Forget every internal state (delay buffers, weights): a fresh run."""
        for arr in (self.e1, self.s, self.l_hat, self.bellman):
            arr[:] = 0.0
        self.J_hat = 0.0
        self._t_last = None

    def describe(self) -> dict[str, Any]:
        """Name and parameters as plain JSON-able values."""
        return {"controller": self.name, **_jsonable(asdict(self.params))}

    def __repr__(self) -> str:
        """``PTCRLC('ptc-rlc' on panda, n=7, dt=0.001, backend='numba', k=…, …)``: the law,
        its robot and its parameters (long arrays shortened)."""
        params = _jsonable(asdict(self.params))
        shown = ", ".join(f"{k}={_short_value(v)}" for k, v in params.items() if k != "dt")
        robot = getattr(getattr(self, "robot", None), "name", "?")
        dt = params.get("dt", "?")
        return f"{type(self).__name__}({self.name!r} on {robot}, n={self.n}, dt={dt}, {shown})"

    def __getstate__(self) -> dict[str, Any]:
        # a lock does not pickle, nor does a fused step (a closure over compiled code)
        return {k: v for k, v in self.__dict__.items() if k not in _TRANSIENT}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._lock = threading.Lock()
        self._checked = self._generic_checked


_TRANSIENT = ("_lock", "_checked", "step_unchecked")


class Stepper(Protocol):
    """One backend of a control law: it owns the run's state (delay buffers, weights or a
    compiled workspace) and the diagnostics array it writes."""

    diagnostics: np.ndarray
    """(len(Diag), n), written by every :meth:`step`."""

    @property
    def J_hat(self) -> float:
        """Critic estimate Ĵ of the last step (0 without a Critic)."""

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        """Torque τ (n,) of the law."""

    def reset(self) -> None:
        """Forget the run's state."""

    def snapshot(self) -> Any:
        """A copy of the run's state and diagnostics (the generic checked step's backup)."""

    def restore(self, saved: Any) -> None:
        """Put back what :meth:`snapshot` copied."""

    def state_finite(self) -> bool:
        """The run's state is finite."""


class SteppedController(Controller):
    """A law with several backends: :meth:`step` runs on a stepper taken from the class's
    ``steppers`` registry ({"numpy": reference, "numba": compiled}) by :meth:`backend_for`.

    The subclass's ``__init__`` prepares what every backend needs (gains, models) and ends
    with :meth:`_start`. The stepper's ``step`` is bound to the instance as
    ``step_unchecked`` (one Python call frame less on the hot path, ≈ 0.1 µs a step), and a
    compiled stepper's fused checked step (``checked_step()``, None where it has none; built
    on the first checked call) as the instance's ``_checked``; ``__getstate__`` drops both
    bindings (closures over compiled code do not pickle) and ``__setstate__`` restores them.
    The snapshot hooks of the generic checked step are the stepper's.
    """

    steppers: ClassVar[Mapping[str, Callable[[Any], Stepper]]]
    stepper: Stepper

    def backend_for(self, params: Any) -> str:
        """The registry key that runs ``params``: ``params.backend`` by default."""
        return str(params.backend)

    def _start(self) -> None:
        """Build the stepper for this controller's params and bind its step."""
        self.stepper = self.steppers[self.backend_for(self.params)](self)
        self._bind()

    def _bind(self) -> None:
        self.diagnostics = self.stepper.diagnostics
        self.step_unchecked = self.stepper.step  # type: ignore[method-assign]  # class docstring
        if getattr(self.stepper, "checked_step", None) is not None:
            self._checked = self._first_checked
        else:
            self._checked = self._generic_checked

    def _first_checked(
        self, t: Any, q: Any, v: Any, q_ref: Any, v_ref: Any, a_ref: Any
    ) -> np.ndarray:
        """Build the stepper's fused checked step on the first checked call (its kernels
        compile then, so a run that never calls ``step`` never compiles them) and take it."""
        fused = self.stepper.checked_step()  # type: ignore[attr-defined]
        self._checked = fused if fused is not None else self._generic_checked
        return self._checked(t, q, v, q_ref, v_ref, a_ref)

    @property
    def backend(self) -> str:
        """The backend actually running (a callable actor_input forces "numpy")."""
        return self.backend_for(self.params)

    @property
    def J_hat(self) -> float:  # type: ignore[override]  # read from the stepper
        """Critic estimate Ĵ of the last step (0 without a Critic)."""
        return self.stepper.J_hat

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        """τ from the stepper (the instance attribute ``step_unchecked`` is the stepper's
        own step)."""
        return self.stepper.step(t, q, v, q_ref, v_ref, a_ref)

    def reset(self) -> None:
        self.stepper.reset()
        self._t_last = None

    def snapshot(self) -> Any:
        return self.stepper.snapshot()

    def restore(self, saved: Any) -> None:
        self.stepper.restore(saved)

    def state_finite(self) -> bool:
        return bool(self.stepper.state_finite())

    def __setstate__(self, state: dict[str, Any]) -> None:
        super().__setstate__(state)  # the stepper rebuilt its views of its state
        self._bind()


def make_params(cls: type, values: dict[str, Any]) -> Any:
    """Build a Params dataclass, rejecting unknown names with the list of known ones."""
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ParameterError(
            f"unknown parameter(s) {unknown} for {cls.__name__}; known: {', '.join(sorted(known))}"
        )
    return cls(**values)


BACKENDS = ("numba", "numpy")


def check_backend(backend: Any) -> None:
    """ParameterError unless ``backend`` is one of :data:`BACKENDS`."""
    if not (isinstance(backend, str) and backend in BACKENDS):
        raise ParameterError(
            f"backend must be one of {BACKENDS} (numba: compiled fast path, numpy: the "
            f"reference), got {backend!r}"
        )


def _short_value(value: Any) -> str:
    """A parameter for a repr: a per-joint list shown as [first, …, last] past 4 values."""
    if isinstance(value, list) and len(value) > 4:
        return f"[{value[0]!r}, …, {value[-1]!r}] ({len(value)})"
    return repr(value)


def _jsonable(d: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, val in d.items():
        if isinstance(val, np.ndarray):
            out[key] = val.tolist()
        elif isinstance(val, tuple):
            out[key] = list(val)
        elif callable(val):
            out[key] = getattr(val, "__name__", "callable")
        else:
            out[key] = val
    return out
