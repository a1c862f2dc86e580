"""Control your own arm: give a URDF path, get PTC-RLC tracking it (no code changes needed).

The URDF is checked (masses, inertias, limits) and loaded with Pinocchio; the controller's
nominal model is the URDF with masses × 1.8, the "true" plant the URDF itself plus friction and
a bounded disturbance. The reference is home + 0.3 sin(t + 0.7 i) rad per joint, kept inside
the joint limits.

Two true-plant settings (see ``ptc_ndof.plant.PlantParams``): ``arm`` (the default for a URDF:
friction 0.5/0.5 and a 4 rad/s² disturbance, both × M_ii(home), torques clipped at the URDF
effort limits) and ``chain`` (0.1/0.1 and 0.5 rad/s², no clipping), used for the generated
chain arms, whose near-zero roll inertia at home makes the ``arm`` disturbance violent.

    python examples/your_own_urdf.py                         # robots/chain_6.urdf
    python examples/your_own_urdf.py path/to/arm.urdf --duration 10 --lock finger1,finger2
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import ptc_ndof
from ptc_ndof import metrics
from ptc_ndof.errors import SimulationDiverged
from ptc_ndof.plant import PlantParams

DEFAULT_URDF = Path(__file__).resolve().parents[1] / "robots" / "chain_6.urdf"
PLANTS = {"arm": PlantParams.for_arm, "chain": PlantParams.for_chain}


def default_urdf() -> Path:
    """robots/chain_6.urdf of this repository, or a freshly generated 6-link chain."""
    if DEFAULT_URDF.is_file():
        return DEFAULT_URDF
    from ptc_ndof.model import chain

    return chain(6)


def main(argv: list[str] | None = None) -> dict[str, float]:
    """Load the URDF, run PTC-RLC, print the robot and the tracking metrics."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "urdf", nargs="?", type=Path, default=None, help="URDF file (default: robots/chain_6.urdf)"
    )
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time, s")
    parser.add_argument("--lock", default="", help="comma-separated joints to lock")
    parser.add_argument(
        "--plant",
        choices=sorted(PLANTS),
        default=None,
        help="true-plant setting (default: chain for the default URDF, else arm)",
    )
    parser.add_argument(
        "--eta-a", type=float, default=None, help="Actor learning rate (default: the paper's 10)"
    )
    args = parser.parse_args(argv)

    urdf = args.urdf or default_urdf()
    lock = tuple(j for j in args.lock.split(",") if j)
    robot = ptc_ndof.load_robot(urdf, lock=lock)
    print(f"{urdf}: {robot.nv} joints, {robot.total_mass():.3g} kg")
    for name, effort in zip(robot.joint_names, robot.effort_limit, strict=True):
        print(f"  {name:<24} effort limit {effort:g} N·m")

    plant = args.plant or ("chain" if args.urdf is None else "arm")
    gains = {} if args.eta_a is None else {"eta_a": args.eta_a}
    scenario = ptc_ndof.Scenario(
        robot=str(urdf),
        lock=lock,
        duration=args.duration,
        plant=PLANTS[plant](),
        controller_params=gains,
    )
    try:
        result = scenario.run(progress=None, robot=robot)
    except SimulationDiverged as exc:  # the partial run is in exc.result
        print(f"diverged ({plant} plant): {exc}", file=sys.stderr)
        raise SystemExit(1) from None
    summary = metrics.summary(result)
    print(f"plant: {plant}")
    for key in ("ss_rms", "e_at_Tc", "torque_tv", "peak_torque", "saturation"):
        print(f"{key:<12} {summary[key]:.4g}")
    return summary


if __name__ == "__main__":
    main()
