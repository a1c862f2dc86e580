"""``ptc-ndof view``: simulate (or load) a run and animate it in meshcat or as an HTML file."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ptc_ndof.cli.common import run_reporting, scenario, scenario_args

VIEW_DURATION = 10.0
"""s, the default simulated time of ``view`` (an animation, not a 50 s study)."""


def add_view(sub: Any) -> None:
    p = sub.add_parser(
        "view",
        help="simulate and animate the run in meshcat (live, or a "
        "self-contained HTML file with --html)",
    )
    scenario_args(p)
    p.set_defaults(duration=VIEW_DURATION)
    p.add_argument(
        "--html",
        default=None,
        metavar="FILE",
        help="write a self-contained HTML animation (plays offline) instead of serving it live",
    )
    p.add_argument("--fps", type=float, default=30.0, help="animation frames per second")
    p.add_argument(
        "--load",
        default=None,
        metavar="RESULT.npz",
        help="animate a result saved by run/compare --out instead of simulating",
    )
    p.add_argument(
        "--no-ghost",
        action="store_true",
        help="do not draw the reference as a translucent ghost robot",
    )
    p.add_argument(
        "--hold",
        type=float,
        default=None,
        metavar="SECONDS",
        help="live viewer: serve this long, then exit (default: until Enter on a "
        "terminal; without one, the animation's length, at most 60 s)",
    )
    p.add_argument(
        "--zmq-url",
        default=None,
        help="draw into a running meshcat-server (e.g. tcp://127.0.0.1:6000)",
    )


def cmd_view(args: argparse.Namespace) -> int:
    from ptc_ndof import viz
    from ptc_ndof.simulation.result import Result
    from ptc_ndof.support.atomic import check_writable

    if args.html:
        check_writable(args.html, "--html file")  # before the run, not after
    result = Result.load(args.load) if args.load else run_reporting(scenario(args), args)
    if result.meta.get("status") == "interrupted":
        print(f"interrupted: animating the partial run (0 … {result.t[-1]:.3g} s)", file=sys.stderr)
    robot = None
    if args.package_dir:  # reload with the meshes' package roots
        from ptc_ndof.viz.meshcat import result_robot

        robot = result_robot(result, package_dirs=args.package_dir)
    if args.html:
        path = viz.save_html(result, args.html, robot, fps=args.fps, ghost=not args.no_ghost)
        print(
            f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB, self-contained: open it in "
            "any browser, it plays offline)"
        )
        return 0
    url = viz.show(
        result, robot, fps=args.fps, ghost=not args.no_ghost, zmq_url=args.zmq_url, loop=True
    )
    print(f"meshcat viewer: {url}", flush=True)
    if args.zmq_url:  # the external server keeps the scene
        return 0
    try:
        _serve(args, result)
    except (KeyboardInterrupt, EOFError):
        pass
    finally:
        viz.close_viewers()
    return 0


def _serve(args: argparse.Namespace, result: Any) -> None:
    """Keep the live viewer up: until Enter on a terminal, else ``--hold`` seconds."""
    import time

    if args.hold is None and sys.stdin is not None and sys.stdin.isatty():
        print("open the URL in a browser; press Enter (or Ctrl-C) to stop", flush=True)
        input()
        return
    span = float(result.t[-1] - result.t[0]) if result.t.size else 0.0
    hold = min(span, 60.0) if args.hold is None else max(args.hold, 0.0)
    if hold > 0:
        print(
            f"serving for {hold:g} s (--hold sets it; --html FILE writes a file instead)",
            flush=True,
        )
        time.sleep(hold)


COMMANDS = [(add_view, cmd_view)]
