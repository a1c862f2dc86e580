"""The task as plain data, and running it: :class:`Scenario` (robot, controller, reference,
true plant, timing; it pickles) builds its world (:meth:`Scenario.world`), asks the designer
for the gains it leaves unset, builds the controller and runs the loop (:meth:`Scenario.run`);
:func:`run_batch` runs many variants of one scenario in lockstep on one world.

It sits above the designer and the simulation and may import them, the controllers, the plant
and the model; only the studies, the command line and the public API import it.
"""

from __future__ import annotations

from ptc_ndof.scenario.batch import BATCH_FIELDS, run_batch
from ptc_ndof.scenario.core import Built, Scenario
from ptc_ndof.scenario.shortcut import run

__all__ = ["BATCH_FIELDS", "Built", "Scenario", "run", "run_batch"]
