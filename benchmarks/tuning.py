"""Default gains against tuned gains on five worlds (the README's "Tuning for your robot").

    python benchmarks/tuning.py                 # every case, 24 trials, 2 jobs
    python benchmarks/tuning.py --case panda --trials 32

Each case is a :class:`ptc_ndof.Scenario` run with the library's default gains (the paper's
law: no reaching cap, no torque limit in the controller) and then :func:`ptc_ndof.tune` on the
same scenario (Optuna TPE, seed 0, batches of ``--jobs`` trials on the joblib backend; the
trials carry the sampled-loop guards). Metrics over t ≥ Tc: RMS and max of ‖e1‖, torque total
variation per second, peak |τ|; the tuning wall time is for the whole search (all trials plus
the defaults' run). It prints a Markdown table.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np

import ptc_ndof
from ptc_ndof import Scenario


@dataclass(frozen=True)
class EnergyInjection:
    """f(t, q, v) = c · v: a disturbance that pumps energy in (the opposite of damping)."""

    c: float = 2.0

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return self.c * np.asarray(v)


@dataclass(frozen=True)
class SquareWave:
    """q_d = A tanh(β sin ωt) per joint: a square wave with smooth (β-sharp) edges."""

    amplitude: tuple[float, ...] = (0.5, 0.3)
    omega: float = 2.0 * math.pi / 2.0  # period 2 s
    beta: float = 6.0

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        A, w, b = np.asarray(self.amplitude), self.omega, self.beta
        s, c = math.sin(w * t), math.cos(w * t)
        th = math.tanh(b * s)
        sech2 = 1.0 - th * th
        v = A * sech2 * b * w * c
        a = A * (sech2 * b * (-w * w * s) - 2.0 * th * sech2 * (b * w * c) ** 2)
        return A * th, v, a


def cases() -> dict[str, Scenario]:
    """The README's five worlds."""
    two_link = ptc_ndof.load_robot("two-link")
    target = ptc_ndof.simulation.references.step_target(two_link)
    return {
        "paper case (two-link, Table 1)": Scenario(duration=10.0),
        "Panda": Scenario(robot="panda", duration=8.0),
        "SO-100 in MuJoCo, unmodelled damping 0.5": Scenario(
            robot="so100", duration=6.0, plant={"engine": "mujoco", "damping": 0.5}
        ),
        "point-mass arm, +2·v, square wave, dt 1e-4": Scenario(
            robot="two-link-point",
            duration=4.0,
            dt=1e-4,
            Tc=1.5,
            reference=SquareWave(),
            disturbance=EnergyInjection(2.0),
            plant={"amplitude": 0.0, "viscous": 0.0, "coulomb": 0.0},
        ),
        "regulation from 3 rad, 40 N·m limit": Scenario(
            reference="step", q0=tuple(target - 3.0), duration=8.0, plant={"torque_limit": 40.0}
        ),
    }


def measure(name: str, scenario: Scenario, trials: int, jobs: int) -> list[dict[str, Any]]:
    """Two rows (defaults, tuned) of one case."""
    found = ptc_ndof.tune(scenario, trials=trials, backend="processes", n_jobs=jobs, seed=0)
    rows = []
    for gains, m, obj in (
        ("defaults", found.default_metrics, found.default_objective),
        ("tuned", found.metrics, found.objective),
    ):
        rows.append(
            {
                "case": name,
                "gains": gains,
                "status": m.get("status"),
                "ss_rms": m.get("ss_rms", math.nan),
                "e_max": m.get("e_max_after_Tc", math.nan),
                "tv": m.get("torque_tv", math.nan),
                "peak": m.get("peak_torque", math.nan),
                "objective": obj,
                "wall": found.meta["wall_time"] if gains == "tuned" else math.nan,
                "pruned": found.meta["pruned"],
                "source": found.source,
            }
        )
    return rows


def markdown(rows: list[dict[str, Any]], trials: int, jobs: int) -> str:
    """The rows as the README's Markdown table."""
    lines = [
        "| case | gains | ss RMS ‖e1‖ [rad] | max ‖e1‖ after Tc [rad] | torque TV [N·m/s] | "
        f"peak τ [N·m] | objective | tuning ({trials} trials, {jobs} jobs) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        tuning = (
            f"{r['wall']:.0f} s, {r['pruned']} pruned, best {r['source']}"
            if r["gains"] == "tuned"
            else ""
        )
        status = "" if r["status"] == "complete" else f" ({r['status']})"
        lines.append(
            f"| {r['case']} | {r['gains']}{status} | {r['ss_rms']:.2e} | "
            f"{r['e_max']:.2e} | {r['tv']:.3g} | {r['peak']:.3g} | "
            f"{r['objective']:.3g} | {tuning} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the requested cases and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--case",
        action="append",
        default=None,
        help="a case name or a unique part of it (repeatable; default: all)",
    )
    parser.add_argument("--trials", type=int, default=24)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    chosen = {
        k: v
        for k, v in cases().items()
        if not args.case or any(c.lower() in k.lower() for c in args.case)
    }
    rows: list[dict[str, Any]] = []
    for name, scenario in chosen.items():
        rows += measure(name, scenario, args.trials, args.jobs)
        print(markdown(rows[-2:], args.trials, args.jobs).splitlines()[-1], file=sys.stderr)
    print(markdown(rows, args.trials, args.jobs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
