"""DOF-scaling study on chain:n (``benchmarks/scaling.py``, ``ptc-ndof bench --scaling``)."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ptc_ndof.errors import ParameterError
from ptc_ndof.studies.bench.timing import (
    PAPER_US_PER_STEP,
    control_block,
    interleaved,
    machine,
    median_of_runs,
    naive_block,
    record_inputs,
    rnea_block,
)
from ptc_ndof.support.atomic import atomic_write, write_text


@dataclass
class ScalingBench:
    """Control-step µs against n on chain:n, with the fitted log-log exponents."""

    n: list[int]
    controller_us: list[float]
    rnea_us: list[float]
    naive_us: list[float]
    controller_over_rnea: list[float]
    exponent_controller: float
    exponent_rnea: float
    exponent_naive: float
    tail_exponents: dict[str, float] | None = None  # the fit over the three largest n


def fit_exponent(n: Sequence[float], us: Sequence[float]) -> float:
    """Least-squares slope p of log(us) = p log(n) + c."""
    return float(np.polyfit(np.log(np.asarray(n, float)), np.log(np.asarray(us, float)), 1)[0])


def bench_scaling(
    ns: Sequence[int] = (2, 4, 8, 16, 32, 64),
    *,
    rounds: int = 20,
    progress: Callable[[str], None] | None = None,
) -> ScalingBench:
    """Control step (compiled ptc-rlc: O(n) kernel + one RNEA) vs the naive CRBA alternative
    on generated chains ``chain:n``."""
    from ptc_ndof.controllers import make_controller

    rows = []
    for n in ns:
        if progress is not None:
            progress(f"chain:{n}")
        built, inputs = record_inputs(f"chain:{n}", steps=200)
        fast = make_controller("ptc-rlc", built.nominal, dt=1e-3, Tc=4.5)
        naive = make_controller("ptc-rlc", built.nominal, dt=1e-3, Tc=4.5)
        t = interleaved(
            {
                "ptc": control_block(fast, inputs),
                "rnea": rnea_block(built.nominal.model, inputs),
                "naive": naive_block(naive, inputs),
            },
            rounds,
        )
        rows.append(
            (
                n,
                *(float(np.median(t[k])) for k in ("ptc", "rnea", "naive")),
                float(np.median(t["ptc"] / t["rnea"])),
            )
        )
    n_, ptc, rnea, naive_t, ratio = (list(col) for col in zip(*rows, strict=True))
    return _scaling(n_, ptc, rnea, naive_t, ratio)


def _scaling(
    n: list[int], ptc: list[float], rnea: list[float], naive: list[float], ratio: list[float]
) -> ScalingBench:
    tail = slice(-3, None) if len(n) >= 3 else slice(None)
    return ScalingBench(
        n=n,
        controller_us=ptc,
        rnea_us=rnea,
        naive_us=naive,
        controller_over_rnea=ratio,
        exponent_controller=fit_exponent(n, ptc),
        exponent_rnea=fit_exponent(n, rnea),
        exponent_naive=fit_exponent(n, naive),
        tail_exponents={
            "controller": fit_exponent(n[tail], ptc[tail]),
            "rnea": fit_exponent(n[tail], rnea[tail]),
            "naive": fit_exponent(n[tail], naive[tail]),
        },
    )


def plot_scaling(bench: ScalingBench, path: str | Path) -> Path:
    """Log-log plot of µs per control step against n (PNG, matplotlib Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.0, 4.2), dpi=120)
    n = np.asarray(bench.n)
    ax.loglog(
        n,
        bench.controller_us,
        "o-",
        label=f"PTC-RLC step, numba + RNEA (slope {bench.exponent_controller:.2f})",
    )
    ax.loglog(n, bench.rnea_us, "s--", label=f"one pin.rnea call (slope {bench.exponent_rnea:.2f})")
    ax.loglog(
        n, bench.naive_us, "^-.", label=f"naive: CRBA M0 u + NLE (slope {bench.exponent_naive:.2f})"
    )
    ax.axhline(PAPER_US_PER_STEP, color="grey", lw=0.8, ls=":")
    ax.text(
        n[0], PAPER_US_PER_STEP * 1.08, "paper: 14.3 µs (2 DOF, MATLAB)", fontsize=8, color="grey"
    )
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ax.set_xticks(n)
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("joints n (chain:n)")
    ax.set_ylabel("µs per control step")
    ax.set_title("Control-step cost against the number of joints")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    try:  # atomic: a failure leaves the previous PNG intact
        atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"), kind="figure")
    finally:
        plt.close(fig)
    return path


def add_scaling_arguments(parser: Any) -> None:
    """The options of ``benchmarks/scaling.py`` (and ``ptc-ndof bench --scaling``)."""
    parser.add_argument("--n", default="2,4,8,16,32,64", help="comma-separated chain sizes")
    parser.add_argument(
        "--repeats", type=int, default=3, help="repeat the whole sweep; report the medians"
    )
    parser.add_argument("--rounds", type=int, default=20, help="interleaved blocks per size")
    parser.add_argument(
        "--out", default="benchmarks/out", help="directory for scaling.png and scaling.json"
    )
    parser.add_argument("--json", action="store_true", help="print the JSON report")


def scaling_report_from_args(
    args: Any, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """:func:`bench_scaling` ``args.repeats`` times, medians, exponents of the medians; writes
    ``scaling.png`` and ``scaling.json`` into ``args.out``."""
    if args.repeats < 1 or args.rounds < 1:
        raise ParameterError("--repeats and --rounds must be ≥ 1")
    try:
        ns = [int(x) for x in args.n.split(",") if x.strip()]
    except ValueError as exc:
        raise ParameterError(f"--n expects comma-separated integers, got {args.n!r}") from exc
    if len(ns) < 2 or min(ns) < 1:
        raise ParameterError("--n needs at least two chain sizes ≥ 1 to fit an exponent")
    runs = [
        asdict(bench_scaling(ns, rounds=args.rounds, progress=progress))
        for _ in range(args.repeats)
    ]
    med = median_of_runs(runs)
    result = _scaling(
        ns, med["controller_us"], med["rnea_us"], med["naive_us"], med["controller_over_rnea"]
    )
    out = Path(args.out)
    png = plot_scaling(result, out / "scaling.png")
    report = {
        "machine": machine(),
        **asdict(result),
        "repeats": args.repeats,
        "runs": runs,
        "png": str(png),
        "paper_us_per_step": PAPER_US_PER_STEP,
        "exponent_fit": "least squares of log µs against log n over all sizes",
    }
    path = out / "scaling.json"
    write_text(path, json.dumps(report, indent=1), kind="report")
    report["json"] = str(path)
    return report


def format_scaling_report(report: dict[str, Any]) -> str:
    """A plain-text table of :func:`scaling_report_from_args`."""
    lines = [f"{'n':>4} {'ctrl µs':>9} {'rnea µs':>9} {'ctrl/rnea':>9} {'naive µs':>9}", "-" * 44]
    for i, n in enumerate(report["n"]):
        lines.append(
            f"{n:>4} {report['controller_us'][i]:>9.2f} {report['rnea_us'][i]:>9.2f} "
            f"{report['controller_over_rnea'][i]:>9.2f} {report['naive_us'][i]:>9.2f}"
        )
    tail = report["tail_exponents"]
    lines.append(
        f"log-log exponents (all n): control step {report['exponent_controller']:.2f}, "
        f"rnea {report['exponent_rnea']:.2f}, naive CRBA {report['exponent_naive']:.2f}"
    )
    lines.append(
        f"over the three largest n: control step {tail['controller']:.2f}, rnea "
        f"{tail['rnea']:.2f}, naive CRBA {tail['naive']:.2f}"
    )
    lines.append(f"wrote {report['png']} and {report['json']}")
    return "\n".join(lines)
