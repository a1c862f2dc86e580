"""Animate a run: a self-contained HTML file (meshcat + three.js, meshes inlined, plays offline).

The measured motion is the solid robot; the reference is the translucent blue ghost. Open the
file in any browser. For a live viewer instead, ``ptc_ndof.viz.show(result)`` returns a URL
(or run ``ptc-ndof view --robot panda``).

    python examples/meshcat_animation.py                            # two-link, 10 s
    python examples/meshcat_animation.py --robot panda --duration 5 --out panda.html
"""

from __future__ import annotations

import argparse
from pathlib import Path

import ptc_ndof
from ptc_ndof import viz


def main(argv: list[str] | None = None) -> Path:
    """Simulate PTC-RLC and write the HTML animation; returns its path."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="two-link", help="robot spec (two-link, panda, ...)")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time, s")
    parser.add_argument("--fps", type=float, default=30.0, help="animation frames per second")
    parser.add_argument("--out", type=Path, default=Path("animation.html"), help="HTML file")
    args = parser.parse_args(argv)

    params = {} if args.robot == "two-link" else {"eta_a": 200.0}
    result = ptc_ndof.run(robot=args.robot, duration=args.duration, progress=None, **params)
    path = viz.save_html(result, args.out, fps=args.fps)  # robot reloaded from result.meta
    print(f"{args.robot}: {result.t.size} steps, final ‖e1‖ = {result.error_norm[-1]:.3g} rad")
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
    return path


if __name__ == "__main__":
    main()
