"""The controller in your own loop, in ten lines: PTC-RLC and the library's true plant stepped
by hand, one control period at a time (``examples/own_loop_mujoco.py`` does the same with a
MuJoCo model of your own). Run: ``python examples/own_loop.py [seconds]``.
"""

import sys

import numpy as np

import ptc_ndof


def main(seconds: float = 10.0) -> None:
    built = ptc_ndof.Scenario(robot="two-link").build()  # PTC-RLC on 1.8 × the masses
    controller, plant, reference = built.controller, built.plant, built.reference
    plant.reset(built.q0, built.v0)
    dt = controller.params.dt
    for k in range(round(seconds / dt)):  # 1 kHz
        t = k * dt
        q, v = plant.measured()  # your sensors
        tau = controller.step(t, q, v, *reference(t))  # N·m, inputs checked
        plant.step(tau, t)  # your actuators and arm
    print(f"|e1| at t = {seconds:g} s: {np.linalg.norm(controller.e1):.2e} rad")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 10.0)
