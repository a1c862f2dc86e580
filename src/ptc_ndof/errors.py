"""Exceptions raised by ptc_ndof.

Every error the library raises on purpose is a subclass of :class:`PtcError`, and its
message names the offending value and says how to fix it. Validation happens at the
boundary (when a controller, plant, reference or scenario is built), never in the hot loop.
"""

from __future__ import annotations

from typing import Any

MAX_MESSAGE = 600
"""Characters of an error message at most: a longer one (a huge value quoted) keeps its
first 420 and last 150 characters, so it still says what is wrong and how to fix it."""


class PtcError(Exception):
    """Base class of every error raised by ptc_ndof; its message is one line of at most
    :data:`MAX_MESSAGE` characters."""

    def __init__(self, *args: Any) -> None:
        if len(args) == 1 and isinstance(args[0], str):
            text = args[0]
            if "\n" in text or "\r" in text or len(text) > MAX_MESSAGE:
                text = " ".join(text[:100_000].split())
            if len(text) > MAX_MESSAGE:
                text = text[:420] + " … " + text[-150:]
            args = (text,)
        super().__init__(*args)


class ParameterError(PtcError, ValueError):
    """A parameter has an impossible value (non-positive time, wrong length, NaN...)."""


class ShapeError(ParameterError):
    """An array has the wrong shape for the robot (e.g. q0 of length 3 on a 7-DOF arm)."""


class UnknownNameError(PtcError, ValueError):
    """A registry name (controller, reference, robot) is unknown; the message lists the known."""


class UnknownJointError(UnknownNameError, KeyError):
    """A joint name is not one of the result's (``result["elbow"]``); the message lists them."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class RobotLoadError(PtcError):
    """A robot could not be loaded (missing file, unknown example-robot-data name, bad lock)."""


class URDFError(RobotLoadError):
    """A URDF is malformed or physically impossible (negative mass, indefinite inertia...)."""


class NoURDFError(RobotLoadError):
    """The robot has no URDF file to rebuild it from in another engine (a model built in code)."""


class JointMismatchError(RobotLoadError):
    """A joint of the Pinocchio model is missing in another engine's import, or differs in kind."""


class FloatingBaseError(RobotLoadError):
    """The model has a floating (free-flyer) base where a fixed-base arm is required."""


class ResourceLimitError(PtcError, MemoryError):
    """A run, view, figure or file would need more memory (or a deeper tree, a bigger file)
    than the limit the user can raise (``PTC_NDOF_MAX_MEMORY``, see :mod:`ptc_ndof.limits`)."""


class ObjectiveError(ParameterError):
    """A tuning objective f(m, m0) raised or returned something that is not a real number."""


class TimeLimitError(PtcError, TimeoutError):
    """A run inside a sweep, a tune or a benchmark took longer than its wall-clock limit
    (:mod:`ptc_ndof.support.deadline`): usually a user callable that hangs or is very slow."""


class PtcWarning(UserWarning):
    """Base class of every warning issued by ptc_ndof."""


class FeasibilityWarning(PtcWarning):
    """The task needs more torque or speed than the arm's limits (see
    :mod:`ptc_ndof.feasibility`): the run will saturate and cannot track the reference."""


class URDFWarning(PtcWarning):
    """A URDF is usable but incomplete (missing inertial, missing limits); a default is used."""


class ParameterWarning(PtcWarning):
    """A parameter is legal but outside a theorem's assumptions (e.g. χ ≤ 1 in Lemma 1)."""


class TrajectoryError(PtcError):
    """A reference trajectory raised or returned values of the wrong shape or non-finite.

    (Not ``ReferenceError``: that name is a Python builtin.)
    """


class DisturbanceError(PtcError):
    """A user disturbance f(t, q, v) raised, or returned a wrong shape or non-finite values."""


class ControllerInputError(ParameterError):
    """``Controller.step`` got inputs it cannot use: not a float array of the robot's size,
    NaN/inf, or a time that does not advance by the controller's dt."""


class MissingDependencyError(PtcError, ImportError):
    """An optional dependency is needed for this feature; the message names the extra to install."""


class VisualizationError(PtcError):
    """Meshcat or plotting failed (bad trajectory shape, viewer could not start)."""


class ResultFileError(PtcError):
    """A saved Result file is truncated, foreign or from an incompatible version."""


class OutputError(PtcError, OSError):
    """An output (result, table, figure, HTML) cannot be written: the message names the file.

    Also an :class:`OSError`, so ``except OSError`` around a save still catches it.
    """


class SimulationDiverged(PtcError):
    """The closed loop produced a non-finite or out-of-bound state, torque or weight.

    Attributes:
        t: Simulated time of the failing step, s.
        joint: Index of the first offending joint (-1 when not joint-specific).
        what: Which quantity diverged ("q", "v", "tau", "weights").
        state: Dict with the last finite q and v.
        result: The partial :class:`~ptc_ndof.simulation.result.Result` up to the last good step.
    """

    def __init__(
        self,
        message: str,
        *,
        t: float,
        joint: int,
        what: str,
        state: dict[str, Any] | None = None,
        result: Any = None,
    ) -> None:
        super().__init__(message)
        self.t = t
        self.joint = joint
        self.what = what
        self.state = state or {}
        self.result = result
