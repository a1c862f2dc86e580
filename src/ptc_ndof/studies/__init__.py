"""Many runs of one task: parameter sweeps (:mod:`~ptc_ndof.studies.sweep`), the tuner
(:mod:`~ptc_ndof.studies.tune`), the benchmark of every controller
(:mod:`~ptc_ndof.studies.benchmark`), the paper's studies and figures
(:mod:`~ptc_ndof.studies.paper`, :mod:`~ptc_ndof.studies.figures`) and the timing benches
(:mod:`~ptc_ndof.studies.bench`).

It sits on top of :class:`~ptc_ndof.scenario.Scenario`, the designer, the simulation and the
viewer; only the command line imports it.
"""
