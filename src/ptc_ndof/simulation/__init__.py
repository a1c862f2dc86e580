"""Running the closed loop: the world built once (robot, nominal model, true plant,
reference), the loop that steps a controller against the plant, the :class:`Result` with its
checks and frames, and the metrics that are functions of it.

Modules: :mod:`~ptc_ndof.simulation.world`, :mod:`~ptc_ndof.simulation.references`,
:mod:`~ptc_ndof.simulation.loop` (:func:`simulate`, the divergence guard),
:mod:`~ptc_ndof.simulation.result` (+ ``result_checks``, ``result_frames``),
:mod:`~ptc_ndof.simulation.metrics`, :mod:`~ptc_ndof.simulation.warmup`.

It may import the controllers, the plant, the model and the shared tooling; never the
designer, the Scenario, a study, the viewer or the command line (a Result finds its plotter
through :func:`~ptc_ndof.simulation.result.register_plotter`).
"""
