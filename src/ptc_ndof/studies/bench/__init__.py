"""Benchmarks of the compiled control step, the simulation loop and the DOF scaling.

Timings on a loaded machine are noisy, so every number here is a ratio measured in one run:
the functions being compared are timed in interleaved blocks (block i of every function, then
block i + 1 of every function, ...), each block's time is divided by its call count, and the
report gives the median over blocks, and the median over blocks of each block's ratio to the
block of the reference call (one ``pin.rnea``, or one ``pin.rnea`` + one ``pin.aba``) timed
right next to it. Blocks are timed in CPU time of the calling thread (``time.thread_time``),
so the time the process spends descheduled on a loaded machine is not counted; wall-clock
numbers are reported beside them.

Inputs are recorded from a short closed-loop run (states, references), so the timed calls see
realistic arguments; the control step keeps its state across the replay, as in a run.

Used by ``benchmarks/step.py``, ``benchmarks/scaling.py`` and ``ptc-ndof bench``.
"""

from ptc_ndof.studies.bench.scaling import (
    ScalingBench,
    add_scaling_arguments,
    bench_scaling,
    fit_exponent,
    format_scaling_report,
    plot_scaling,
    scaling_report_from_args,
)
from ptc_ndof.studies.bench.step import (
    StepBench,
    add_step_arguments,
    bench_robot,
    compile_cost,
    format_step_report,
    long_run,
    step_report,
    step_report_from_args,
)
from ptc_ndof.studies.bench.timing import PAPER_US_PER_STEP, interleaved, machine, record_inputs

__all__ = [
    "PAPER_US_PER_STEP",
    "ScalingBench",
    "StepBench",
    "add_scaling_arguments",
    "add_step_arguments",
    "bench_robot",
    "bench_scaling",
    "compile_cost",
    "fit_exponent",
    "format_scaling_report",
    "format_step_report",
    "interleaved",
    "long_run",
    "machine",
    "plot_scaling",
    "record_inputs",
    "scaling_report_from_args",
    "step_report",
    "step_report_from_args",
]
