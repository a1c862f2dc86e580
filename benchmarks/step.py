"""Control-step and simulated-step timings; a thin wrapper of ptc_ndof.bench.

    python benchmarks/step.py                 # table: two-link, panda, chain:16
    python benchmarks/step.py --json          # one JSON object
    python benchmarks/step.py --robots panda --repeats 3 --no-long --no-compile

Every ratio is measured within one run (interleaved blocks, thread CPU time); with
``--repeats R`` the whole measurement runs R times and the report gives each number's median
over the repeats (and keeps the individual runs under "runs").
"""

from __future__ import annotations

import argparse
import json
import sys

from ptc_ndof.studies import bench


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    bench.add_step_arguments(parser)
    args = parser.parse_args(argv)
    report = bench.step_report_from_args(
        args, progress=lambda s: print(f"... {s}", file=sys.stderr)
    )
    print(json.dumps(report, indent=1) if args.json else bench.format_step_report(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
