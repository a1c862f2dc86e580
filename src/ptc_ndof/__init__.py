"""ptc_ndof: PTC-RLC (predefined-time sliding-mode control + Actor-Critic RBF learning) on any
URDF robot arm, with Pinocchio as the nominal model and the true plant.

Quick start::

    import ptc_ndof
    result = ptc_ndof.Scenario().run()          # the paper's 2-DOF case, PTC-RLC
    print(ptc_ndof.metrics.summary(result))

The package is one folder per part of the design (docs/design.md draws the tree); each part
imports only the parts below it:

- :mod:`~ptc_ndof.errors` and :mod:`~ptc_ndof.support`: the error family and shared tooling;
- :mod:`~ptc_ndof.numerics`: compiled helpers both sides of the loop use;
- :mod:`~ptc_ndof.model`: the robot (loading, checks, the registry) and
  :mod:`~ptc_ndof.laws`: the paper's equations;
- :mod:`~ptc_ndof.controllers` (the laws on the nominal model) and :mod:`~ptc_ndof.plant`
  (the true system);
- :mod:`~ptc_ndof.simulation`: the world built once, the loop, the result and its metrics;
- :mod:`~ptc_ndof.design`: gains from the world; :mod:`~ptc_ndof.scenario` above it;
- :mod:`~ptc_ndof.viz`, :mod:`~ptc_ndof.studies` (sweeps, tuning, benchmarks, the paper) and
  :mod:`~ptc_ndof.cli` at the top.
"""

from __future__ import annotations

from ptc_ndof import errors, viz  # viz imports matplotlib/meshcat lazily
from ptc_ndof.controllers import CONTROLLERS, Controller, make_controller
from ptc_ndof.design import gains
from ptc_ndof.design.certify import Certificate, certify
from ptc_ndof.design.gains import suggest_gains, uncertainty_bound
from ptc_ndof.errors import PtcError
from ptc_ndof.model import Robot, load_robot
from ptc_ndof.plant import Plant, PlantParams
from ptc_ndof.scenario import Scenario, run, run_batch
from ptc_ndof.simulation import metrics
from ptc_ndof.simulation.loop import DivergenceGuard, simulate
from ptc_ndof.simulation.references import Reference, make_reference
from ptc_ndof.simulation.result import Result
from ptc_ndof.studies.benchmark import benchmark, benchmark_figure
from ptc_ndof.studies.sweep import SweepTable, sweep
from ptc_ndof.studies.tune import TuneResult, tune
from ptc_ndof.support.version import __version__

__all__ = [
    "CONTROLLERS",
    "Certificate",
    "Controller",
    "DivergenceGuard",
    "Plant",
    "PlantParams",
    "PtcError",
    "Reference",
    "Result",
    "Robot",
    "Scenario",
    "SweepTable",
    "TuneResult",
    "__version__",
    "benchmark",
    "benchmark_figure",
    "certify",
    "errors",
    "gains",
    "load_robot",
    "make_controller",
    "make_reference",
    "metrics",
    "run",
    "run_batch",
    "simulate",
    "suggest_gains",
    "sweep",
    "tune",
    "uncertainty_bound",
    "viz",
]
