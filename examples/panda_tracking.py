"""PTC-RLC on the Franka Panda (7 DOF, fingers locked), against the Baseline without learning.

The paper's gains with a faster Actor (η_a = 200) track the Panda's sine reference to ~2e-2 rad
with a small robust gain k = 9.9; the Baseline with the same k is ~1 rad off, and needs k = 40
(more torque activity, peaks near the effort limits) to come close. Learning lets the robust
gain stay small: the paper's thesis on a real arm.

    python examples/panda_tracking.py                  # 20 s
    python examples/panda_tracking.py --duration 3 --out panda.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import ptc_ndof
from ptc_ndof import metrics

COLUMNS = ("ss_rms", "e_at_Tc", "torque_tv", "peak_torque", "saturation")


def main(argv: list[str] | None = None) -> dict[str, dict[str, float]]:
    """Run PTC-RLC and two Baselines on the Panda, print metrics, optionally plot PTC-RLC."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time, s")
    parser.add_argument("--out", type=Path, default=None, help="quick-look PNG of PTC-RLC")
    args = parser.parse_args(argv)

    robot = ptc_ndof.load_robot("panda")  # loaded once, shared by the runs
    print(f"{robot.name}: {robot.nv} joints {robot.joint_names}")
    panda = ptc_ndof.Scenario(robot="panda", duration=args.duration)
    runs = {
        "PTC-RLC (eta_a=200)": panda.with_params(controller="ptc-rlc", eta_a=200.0),
        "Baseline (k=9.9)": panda.with_params(controller="baseline"),
        "Baseline (k=40)": panda.with_params(controller="baseline", k=40.0),
    }
    results = {label: scenario.run(progress=None, robot=robot)
               for label, scenario in runs.items()}

    rows = {label: {key: metrics.summary(res)[key] for key in COLUMNS}
            for label, res in results.items()}
    print(f"{'controller':<20}" + "".join(f"{key:>14}" for key in COLUMNS))
    for label, row in rows.items():
        print(f"{label:<20}" + "".join(f"{row[key]:>14.4g}" for key in COLUMNS))

    if args.out is not None:
        results["PTC-RLC (eta_a=200)"].plot(args.out)
        print(f"quick look written to {args.out}")
    return rows


if __name__ == "__main__":
    main()
