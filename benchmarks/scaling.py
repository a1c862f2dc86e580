"""Control-step cost against the number of joints on generated chains.

    python benchmarks/scaling.py                       # n = 2, 4, 8, 16, 32, 64
    python benchmarks/scaling.py --out benchmarks/out  # PNG + JSON there (the default)

Fits the log-log exponent of µs per step against n for the compiled PTC-RLC step (O(n)
kernel + one RNEA), one pin.rnea call, and the naive alternative (explicit CRBA M0, dense
M0 @ u, nonLinearEffects); writes scaling.png and scaling.json. A thin wrapper of
ptc_ndof.bench.
"""

from __future__ import annotations

import argparse
import json
import sys

from ptc_ndof.studies import bench


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    bench.add_scaling_arguments(parser)
    args = parser.parse_args(argv)
    report = bench.scaling_report_from_args(
        args, progress=lambda s: print(f"... {s}", file=sys.stderr)
    )
    print(json.dumps(report, indent=1) if args.json else bench.format_scaling_report(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
