"""A user's script against the public API, type-checked (never run) by tests/test_typing.py:
mypy must accept it with the project's settings, so the public signatures say what they take
and return."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

import ptc_ndof
from ptc_ndof import Result, Scenario, TuneResult


def main() -> None:
    result: Result = ptc_ndof.run(robot="UR5", controller="CT-PD", duration=1.0, kp=400.0)
    angles: np.ndarray = result.q  # the same coordinates as result.q_ref
    first = result[result.joint_names[0]]
    error: np.ndarray = first.e1
    applied: np.ndarray = result.tau_applied
    figure: Figure = result.plot(joints=[result.joint_names[0]], signal="e1")
    result.plot(ax=figure.axes[0], joints=[0])
    wide = result.to_pandas(wide=True)
    found: TuneResult = ptc_ndof.tune(ptc_ndof.Scenario(robot="panda"), trials=4)
    tuned: Result = found.scenario.run()
    steady: float = ptc_ndof.metrics.summary(tuned)["ss_rms"]
    again = Scenario(robot="ur5", duration=2.0).with_params(k=20.0).run(progress=False)
    print(angles.shape, error.shape, applied.shape, wide.shape, steady, len(again))


if __name__ == "__main__":
    main()
