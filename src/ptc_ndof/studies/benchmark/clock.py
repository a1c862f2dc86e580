"""The step cost in RNEAs: one ``pin.rnea`` on each robot, timed in the calling process
before the matrix and after each run comes back (under the matrix's load), and the columns a
row gets from it (``rnea_us``, ``step_over_rnea``, and where a run diverged)."""

from __future__ import annotations

import math
import re
import time
from typing import Any

import numpy as np

from ptc_ndof.model.robot import Robot

__all__ = ["RneaClock", "finish_row", "rnea_us"]

_DIVERGED = re.compile(r"at t = (?P<t>\S+) s: (?P<what>\w+) of joint (?P<joint>-?\d+)")


def rnea_us(robot: Robot, calls: int = 500, rounds: int = 7) -> float:
    """µs of one ``pin.rnea`` on ``robot`` (median over ``rounds`` blocks of ``calls``)."""
    return float(np.median(RneaClock(robot).blocks(calls, rounds)))


class RneaClock:
    """Times ``pin.rnea`` on one robot (wall clock, as the simulation's ``us_per_step``)."""

    def __init__(self, robot: Robot) -> None:
        self.model, self.data = robot.model, robot.model.createData()
        rng = np.random.default_rng(0)
        self.q = robot.q_home.copy()
        self.v, self.a = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        self.samples: list[float] = []

    def blocks(self, calls: int, rounds: int) -> list[float]:
        """Time ``rounds`` blocks of ``calls`` RNEAs; µs per call of each (also kept)."""
        import pinocchio as pin

        pin.rnea(self.model, self.data, self.q, self.v, self.a)  # warm up
        out = []
        for _ in range(rounds):
            start = time.perf_counter()
            for _ in range(calls):
                pin.rnea(self.model, self.data, self.q, self.v, self.a)
            out.append((time.perf_counter() - start) / calls * 1e6)
        self.samples += out
        return out

    def median(self) -> float:
        return float(np.median(self.samples))


def finish_row(row: dict[str, Any], rnea: float) -> dict[str, Any]:
    """Add the RNEA columns and, for a diverged run, when, which joint and what."""
    step = row.get("us_per_step")
    row["rnea_us"] = rnea
    ok = isinstance(step, (int, float)) and math.isfinite(step) and rnea > 0
    row["step_over_rnea"] = float(step) / rnea if ok and step is not None else math.nan
    found = _DIVERGED.search(row.get("error") or "") if row["status"] == "diverged" else None
    row["diverged_at"] = float(row["t_end"]) if row["status"] == "diverged" else None
    row["diverged_joint"] = int(found["joint"]) if found else None
    row["diverged_what"] = found["what"] if found else None
    return row
