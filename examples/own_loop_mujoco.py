"""The controller in your own loop: PTC-RLC drives a MuJoCo model you stepped by hand.

MuJoCo loads the two-link arm's URDF itself (your simulator, with joint damping the nominal
model does not know); every millisecond we read (q, v), ask ``Controller.step`` for τ and
apply it. Nothing of ptc_ndof's simulate() or plant is used. Run:
``python examples/own_loop_mujoco.py [seconds]``.
"""

import sys

import mujoco
import numpy as np

from ptc_ndof import Scenario
from ptc_ndof.model import shipped_path

seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
model = mujoco.MjModel.from_xml_path(str(shipped_path("two-link")))  # your simulator
model.opt.timestep = 1e-3  # = the controller's dt
model.dof_damping[:] = 0.3  # N·m·s/rad, unknown to the controller
data = mujoco.MjData(model)
built = Scenario(robot="two-link").build()  # PTC-RLC on 1.8 × the masses, sine reference
controller, reference = built.controller, built.reference
data.qpos[:] = built.q0
errors = []
for k in range(round(seconds / controller.params.dt)):
    t = k * controller.params.dt
    q, v = data.qpos.copy(), data.qvel.copy()  # your sensors (copies: MuJoCo reuses them)
    q_ref, v_ref, a_ref = reference(t)
    tau = controller.step(t, q, v, q_ref, v_ref, a_ref)  # N·m; checked inputs
    data.qfrc_applied[:] = tau  # your actuators
    mujoco.mj_step(model, data)
    errors.append(float(np.abs(q_ref - q).max()))
tail = errors[-len(errors) // 5 :]
print(f"max |e1| over the last {seconds / 5:g} s: {max(tail):.3e} rad")
