"""PTC-RLC (library default gains) against true plants the nominal model does not know: MuJoCo
as the engine, joint damping, rotor armature, dry friction and a 1 kg payload.

    python benchmarks/true_plants.py                          # panda, ur5, z1; 10 s each
    python benchmarks/true_plants.py --robots panda --duration 5

Each row is the robot's default scenario (nominal masses 1.8 × true, its default disturbance
and saturation, :func:`ptc_ndof.plant.default_plant_params`) with the true plant changed as the
"extra physics" column says; the controller never sees the change. Prints the Markdown table
of the README: ss_rms (rad, RMS of ‖e1‖ after Tc), torque total
variation (N·m/s), peak torque (N·m), and ss_rms relative to the Pinocchio row.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from ptc_ndof import Scenario, metrics
from ptc_ndof.errors import SimulationDiverged

CASES: dict[str, tuple[str, dict[str, Any]]] = {
    "none": ("pinocchio", {}),
    "none (MuJoCo)": ("mujoco", {}),
    "damping 1 N·m·s/rad": ("mujoco", {"damping": 1.0}),
    "armature 0.1 kg·m²": ("mujoco", {"armature": 0.1}),
    "friction loss 1 N·m": ("mujoco", {"friction_loss": 1.0}),
    "payload 1 kg": ("pinocchio", {"payload": 1.0}),
    "payload 1 kg (MuJoCo)": ("mujoco", {"payload": 1.0}),
    "all of the above": (
        "mujoco",
        {"damping": 1.0, "armature": 0.1, "friction_loss": 1.0, "payload": 1.0},
    ),
}
"""Row label → (engine, PlantParams overrides)."""


def run_case(robot: str, engine: str, extra: dict[str, Any], duration: float) -> dict[str, Any]:
    """One row: the metrics of the default scenario on the changed true plant."""
    scn = Scenario(robot=robot, duration=duration, plant={"engine": engine, **extra})
    try:
        summary = metrics.summary(scn.run())
    except SimulationDiverged as exc:
        return {"status": f"diverged at t = {exc.t:.2f} s"}
    return {"status": "ok", **summary}


def table(robots: list[str], duration: float) -> str:
    """The Markdown table over ``robots`` × :data:`CASES`."""
    lines = [
        "| robot | engine | extra physics | ss_rms [rad] | rel. | torque TV [N·m/s] "
        "| peak torque [N·m] |",
        "|---|---|---|---|---|---|---|",
    ]
    for robot in robots:
        base = math.nan
        for label, (engine, extra) in CASES.items():
            print(f"... {robot}: {label}", file=sys.stderr, flush=True)
            row = run_case(robot, engine, extra, duration)
            if row["status"] != "ok":
                lines.append(f"| {robot} | {engine} | {label} | {row['status']} | | | |")
                continue
            if label == "none":
                base = row["ss_rms"]
            lines.append(
                f"| {robot} | {engine} | {label} | {row['ss_rms']:.3g} | "
                f"{row['ss_rms'] / base:.2f} | {row['torque_tv']:.4g} | "
                f"{row['peak_torque']:.4g} |"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", default="panda,ur5,z1", help="comma-separated robot specs")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time, s")
    args = parser.parse_args(argv)
    robots = [r.strip() for r in args.robots.split(",") if r.strip()]
    print(table(robots, args.duration))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
