"""The Pinocchio engine of the true plant: :class:`Plant`, stepped with ``pin.aba`` (the
equations are in :mod:`ptc_ndof.plant`'s docstring); its compiled Euler step is
:mod:`ptc_ndof.plant.kernel`."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import ParameterError, ShapeError
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant.disturbance import Disturbance, DisturbanceFn
from ptc_ndof.plant.params import PlantParams
from ptc_ndof.support import validation
from ptc_ndof.support.limits import require_memory
from ptc_ndof.support.types import Gain
from ptc_ndof.support.validation import per_joint

ABA_CONVENTION = pin.Convention.LOCAL
"""The ABA of a single run: Pinocchio's default (LOCAL frames). ``pin.abaInParallel``, which
the batched loop (:mod:`ptc_ndof.simulation.batch`) calls, runs the WORLD-frame variant: the
two agree to about 1e-14 of the acceleration, so a batched variant matches its single run to
round-off (``tests/test_batch.py``: summaries to 1e-9), not bit for bit."""


class Plant:
    """The true arm, stepped with ``pin.aba``.

    Args:
        robot: The true robot (its URDF; the controller gets a scaled copy).
        params: Friction, disturbance, sensor and actuator settings.
        dt: s, integration step (= control period).
        seed: Seed of the sensor-noise generator (re-seeded by :meth:`reset`).
        disturbance: The user's f(t, q, v) -> (nv,) N·m, added to :meth:`disturbance`
            (:mod:`ptc_ndof.disturbance`; checked at every call and once by :meth:`reset`).
    """

    def __init__(
        self,
        robot: Robot,
        params: PlantParams,
        dt: float,
        seed: int = 0,
        disturbance: DisturbanceFn | None = None,
    ) -> None:
        if not isinstance(params, PlantParams):
            raise ParameterError(f"plant params must be a PlantParams, got {type(params).__name__}")
        validation.positive_scalar("dt", dt, "s")
        self.seed = validation.seed(seed)
        self.robot = robot.with_payload(params.payload)
        self.params = params
        self.dt = float(dt)
        self.model = self.robot.model
        self.data = self.model.createData()
        n = self.model.nv
        self.n = n
        self.extra = None if disturbance is None else Disturbance(disturbance, n)
        scale = (
            np.diag(self.robot.mass_matrix()).copy()
            if params.units == "acceleration"
            else np.ones(n)
        )
        self.viscous = scale * _per_joint("viscous", params.viscous, n)
        self.coulomb = scale * _per_joint("coulomb", params.coulomb, n)
        self.amplitude = scale * _per_joint("amplitude", params.amplitude, n)
        self.phases = params.phase_step * np.arange(n)
        self.effort = (
            self.robot.effort_limit
            if params.torque_limit is None
            else _per_joint("torque_limit", params.torque_limit, n)
        )
        self.euclidean = self.robot.is_euclidean
        self.q = self.robot.q_home.copy()
        self.v = np.zeros(n)
        self.tau_applied = np.zeros(n)
        # Sensors and actuators (module docstring); ideal_sensors: measured() is the state.
        self.ideal_sensors = params.ideal_sensors
        self.noise_q = _per_joint("noise_q", params.noise_q, n)
        self.noise_v = _per_joint("noise_v", params.noise_v, n)
        cutoff = float(params.velocity_cutoff)
        self.filter_gain = 1.0 - math.exp(-2.0 * math.pi * cutoff * self.dt) if cutoff else 1.0
        self.rng = np.random.default_rng(self.seed)
        self.q_meas, self.v_meas = self.q, self.v
        require_memory(
            8.0 * params.delay_steps * n,
            f"plant would need {{size}} for its delay line (delay_steps = {params.delay_steps})",
            "use a shorter delay_steps",
        )
        self.tau_queue = np.zeros((params.delay_steps, n))
        self.queue_pos = 0
        self._setup_fast_path()

    def reset(self, q0: np.ndarray, v0: np.ndarray) -> None:
        """Set the state (q0 (nq,), v0 (nv,)), validated."""
        try:
            q0 = np.asarray(q0, dtype=float)
            v0 = np.asarray(v0, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ParameterError(
                f"initial state must be numbers: q0 ({self.model.nq},), v0 ({self.n},); "
                f"got q0 = {q0!r}, v0 = {v0!r}"
            ) from exc
        if q0.shape != (self.model.nq,) or v0.shape != (self.n,):
            raise ShapeError(
                f"initial state has q0 {q0.shape}, v0 {v0.shape}; expected q0 ({self.model.nq},)"
                f" and v0 ({self.n},)"
            )
        if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(v0))):
            raise ParameterError("initial state q0/v0 contains NaN or inf")
        self.q = q0.copy()
        self.v = v0.copy()
        self.tau_applied = np.zeros(self.n)
        self.rng = np.random.default_rng(self.seed)
        self.tau_queue[:] = 0.0
        self.queue_pos = 0
        self.v_meas = self.v.copy()
        if self.extra is not None:
            self.extra.check(0.0, self.q, self.v)
        self._sense()
        self._setup_fast_path()

    def measured(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) as the controller's sensors report them at the current step.

        The exact state when :attr:`ideal_sensors`; else the noisy, filtered sample drawn once
        per step (by :meth:`reset` and :meth:`step`), so calling this twice gives the same
        values.
        """
        if self.ideal_sensors:
            return self.q, self.v
        return self.q_meas, self.v_meas

    def _sense(self) -> None:
        """Draw the measurement of the current state (noise, then the velocity filter)."""
        if self.ideal_sensors:
            self.q_meas, self.v_meas = self.q, self.v
            return
        n = self.n
        q_noise = self.noise_q * self.rng.standard_normal(n)
        v_raw = self.v + self.noise_v * self.rng.standard_normal(n)
        self.q_meas = self._integrate(self.q, q_noise, 1.0)
        self.v_meas = self.v_meas + self.filter_gain * (v_raw - self.v_meas)

    def actuated(self, tau: np.ndarray) -> np.ndarray:
        """The torque the actuators receive at this step: ``tau`` delayed by ``delay_steps``.

        Pushes ``tau`` into the delay line and returns the command of m steps ago (zeros during
        the first m steps), saturated by :meth:`applied`.
        """
        if self.tau_queue.shape[0] == 0:
            return self.applied(tau)
        old = self.tau_queue[self.queue_pos].copy()
        self.tau_queue[self.queue_pos] = tau
        self.queue_pos = (self.queue_pos + 1) % self.tau_queue.shape[0]
        return self.applied(old)

    def disturbance(self, t: float, v: np.ndarray, q: np.ndarray | None = None) -> np.ndarray:
        """d(t, v): friction plus the sinusoidal disturbance, plus the user's f(t, q, v) if
        given (q: the configuration of this stage, default the current state), N·m."""
        d = (
            -self.viscous * v
            - self.coulomb * np.sign(v)
            + self.amplitude * np.sin(self.params.omega * t + self.phases)
        )
        if self.extra is not None:
            d = d + self.extra(t, self.q if q is None else q, v)
        return d

    def applied(self, tau: np.ndarray) -> np.ndarray:
        """Torque reaching the joints (clipped to the effort limits when saturating)."""
        if self.params.saturate or self.params.torque_limit is not None:
            return np.clip(tau, -self.effort, self.effort)
        return tau

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, t: float) -> np.ndarray:
        """q'' = ABA(q, v, τ + d)."""
        return pin.aba(self.model, self.data, q, v, tau + self.disturbance(t, v, q), ABA_CONVENTION)

    def step(self, tau: np.ndarray, t: float) -> None:
        """Advance the state by dt with the command ``tau`` (delayed, saturated, then held over
        [t, t + dt]) and draw the next measurement."""
        if self._fast is not None:  # (normally bound straight to _step_fast, see below)
            self._step_fast(tau, t)
            return
        tau = self.actuated(tau)
        self.tau_applied = tau
        self._advance(tau, t)
        if not self.ideal_sensors:
            self._sense()

    def _advance(self, tau: np.ndarray, t: float) -> None:
        dt = self.dt
        if self.params.integrator == "euler":
            self.v = self.v + dt * self.acceleration(self.q, self.v, tau, t)
            self.q = self._integrate(self.q, self.v, dt)
            return
        q, v = self.q, self.v
        a1 = self.acceleration(q, v, tau, t)
        v2 = v + 0.5 * dt * a1
        q2 = self._integrate(q, v, 0.5 * dt)
        a2 = self.acceleration(q2, v2, tau, t + 0.5 * dt)
        v3 = v + 0.5 * dt * a2
        q3 = self._integrate(q, v2, 0.5 * dt)
        a3 = self.acceleration(q3, v3, tau, t + 0.5 * dt)
        v4 = v + dt * a3
        q4 = self._integrate(q, v3, dt)
        a4 = self.acceleration(q4, v4, tau, t + dt)
        self.q = self._integrate(q, (v + 2 * v2 + 2 * v3 + v4) / 6.0, dt)
        self.v = v + dt * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0

    def _setup_fast_path(self) -> None:
        """Use the compiled Euler step (:meth:`_step_fast`) when it is the same computation:
        semi-implicit Euler on a Euclidean arm, ideal sensors, no delay, no user disturbance
        f(t, q, v) (Python code in the step anyway), and none of disturbance / applied /
        acceleration / _advance overridden. Re-read at every reset,
        so changed coefficients (viscous, coulomb, amplitude, phases, effort) take effect."""
        cls = type(self)
        self.__dict__.pop("step", None)
        plain = cls.step is Plant.step and all(
            getattr(cls, name) is getattr(Plant, name) and name not in self.__dict__
            for name in ("disturbance", "applied", "acceleration", "_advance")
        )
        if not (
            plain
            and self.ideal_sensors
            and self.euclidean
            and self.extra is None
            and self.params.integrator == "euler"
        ):
            self._fast = None
            return
        from ptc_ndof.numerics.dispatch import entry_point
        from ptc_ndof.plant import kernel as pk

        coeffs = np.zeros((len(pk.PlantCoeff), self.n))
        coeffs[pk.PlantCoeff.VISCOUS], coeffs[pk.PlantCoeff.COULOMB] = self.viscous, self.coulomb
        coeffs[pk.PlantCoeff.AMPLITUDE], coeffs[pk.PlantCoeff.PHASE] = self.amplitude, self.phases
        coeffs[pk.PlantCoeff.EFFORT] = self.effort
        saturate = bool(self.params.saturate or self.params.torque_limit is not None)
        pw = pk.plant_buffer(coeffs, float(self.params.omega), saturate, self.dt)
        # euler_update only ever sees arrays made here and by pin.aba: skip numba's dispatch
        euler = entry_point(pk.euler_update, 6)
        self._fast = (pk.plant_forces, euler, pw, pw[-self.n :], self.model, self.data, self.n)
        # the q, v arrays the fast step made last
        self._fast_state: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
        self.step = self._step_fast  # type: ignore[method-assign]  # one call frame less

    def _step_fast(self, tau: np.ndarray, t: float) -> None:
        """τ_applied and τ_applied + d(t, v) in one kernel, ``pin.aba``, then v ← v + dt a,
        q ← q + dt v in another: the numbers of :meth:`applied`, :meth:`disturbance` and
        :meth:`_advance` (Euler), without the numpy temporaries."""
        forces, euler, pw, total, model, data, n = self._fast  # type: ignore[misc]
        if type(tau) is not np.ndarray:
            tau = np.asarray(tau, dtype=float)
        q, v = self.q, self.v
        if q is not self._fast_state[0] or v is not self._fast_state[1]:  # set from outside
            q = self.q = np.ascontiguousarray(q, dtype=float).reshape(-1)
            v = self.v = np.ascontiguousarray(v, dtype=float).reshape(-1)
        applied = np.empty(n)
        forces(t, v, tau, pw, applied)
        a = pin.aba(model, data, q, v, total, ABA_CONVENTION)
        q_new, v_new = np.empty(n), np.empty(n)
        euler(q, v, a, pw, q_new, v_new)
        self.tau_applied = applied
        self.q = self.q_meas = q_new
        self.v = self.v_meas = v_new
        self._fast_state = (q_new, v_new)

    def _integrate(self, q: np.ndarray, v: np.ndarray, dt: float) -> np.ndarray:
        if self.euclidean:
            return q + dt * v
        return pin.integrate(self.model, q, dt * v)

    def energy(self) -> float:
        """Kinetic + potential energy of the current state, J (for integrator tests)."""
        kinetic = pin.computeKineticEnergy(self.model, self.data, self.q, self.v)
        return float(kinetic + pin.computePotentialEnergy(self.model, self.data, self.q))


def _per_joint(name: str, value: Gain, n: int) -> np.ndarray:
    """A plant coefficient as (n,) finite values ≥ 0."""
    return per_joint(f"plant {name}", value, n, allow_zero=True)
