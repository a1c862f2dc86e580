"""One palette everywhere: every controller is drawn in its own colour (the class attribute
``colour`` of its registry entry) in the compare figures, the ``figures`` suite, the studies and
the benchmark figure. Colours are read back from the figures' legends."""

from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.colors import to_hex

from ptc_ndof.controllers import CONTROLLERS
from ptc_ndof.scenario import Scenario
from ptc_ndof.studies import figures
from ptc_ndof.studies.paper import STUDIES, plot_study
from ptc_ndof.studies.sweep import SweepTable
from ptc_ndof.viz import palette, plots

COMPARED = ("ptc-rlc", "baseline", "ntsmc", "ctpd")  # four that once shared an orange


def _handle_colour(handle) -> str:
    for getter in ("get_color", "get_markeredgecolor", "get_edgecolor", "get_facecolor"):
        if hasattr(handle, getter):
            value = getattr(handle, getter)()
            value = value[0] if isinstance(value, np.ndarray) and value.ndim == 2 else value
            return to_hex(value)
    raise AssertionError(f"no colour on {handle!r}")


def _legend_entries(fig) -> list[tuple[str, str]]:
    """(text, colour) of every legend entry of ``fig`` (axes legends and figure legends)."""
    legends = [ax.get_legend() for ax in fig.get_axes() if ax.get_legend()] + list(fig.legends)
    return [
        (text.get_text(), _handle_colour(handle))
        for legend in legends
        for text, handle in zip(legend.get_texts(), legend.legend_handles, strict=True)
    ]


def _controller_in(text: str) -> str | None:
    """The registry name of the controller a legend entry is about, if any: its display label
    as the run's name ("PTC-RLC", "PTC-RLC: peak …", "Baseline (k = 40) …",
    "high-frequency · NTSMC …"); annotations ("paper: PTC-RLC < 1e-2") are not runs."""
    for name, cls in CONTROLLERS.items():
        if re.search(rf"(^|· ){re.escape(cls.label)}($|[:( ])", text):
            return name
    return None


def _check(fig, expect_at_least: int) -> set[str]:
    """Every run entry is in its controller's palette colour; returns the controllers seen."""
    seen = set()
    for text, colour in _legend_entries(fig):
        name = _controller_in(text)
        if name is not None:
            assert colour == palette.controller_colour(name), (text, colour)
            seen.add(name)
    assert len(seen) >= expect_at_least, seen
    return seen


def test_palette_is_one_mapping_read_from_the_controller_classes():
    colours = palette.palette()
    assert set(colours) == set(CONTROLLERS)
    assert len(set(colours.values())) == len(colours)  # no two controllers share a colour
    for name, cls in CONTROLLERS.items():
        assert cls.colour == colours[name]  # each law brings its own
        assert palette.controller_label(name) == cls.label
    assert palette.controller_colour("ptc-rlc") == "#d62728"
    assert palette.controller_colour("no-such-law") == palette.OTHER


def test_a_controller_without_colour_gets_a_spare_one(monkeypatch):
    class NewLaw(CONTROLLERS["ctpd"]):
        name, label, colour = "new-law", "NewLaw", None

    monkeypatch.setitem(CONTROLLERS, "new-law", NewLaw)
    spare = palette.controller_colour("new-law")
    assert spare in palette.SPARE and spare not in {c.colour for c in CONTROLLERS.values()}


def test_shades_run_light_to_dark_around_the_colour():
    light, mid, dark = palette.shades("#d62728", 3)
    assert mid == "#d62728"
    brightness = [sum(int(c[i : i + 2], 16) for i in (1, 3, 5)) for c in (light, mid, dark)]
    assert brightness[0] > brightness[1] > brightness[2]


@pytest.fixture(scope="module")
def four() -> dict:
    base = Scenario(duration=0.6, Tc=0.5)
    return {name: base.with_params(controller=name).run() for name in COMPARED}


def test_compare_figures_colour_lower_case_labels_by_controller(four, tmp_path, monkeypatch):
    """``compare`` keys its runs by registry name ("ptc-rlc"): the colour and legend still come
    from the controller, and four controllers get four colours."""
    from ptc_ndof.cli.run import compare_figures

    drawn = []
    original = plots.save_figure
    monkeypatch.setattr(
        plots,
        "save_figure",
        lambda fig, path, dpi=plots.DPI: drawn.append(fig) or original(fig, path, dpi),
    )
    compare_figures(four, tmp_path)
    assert len(drawn) == 4  # tracking ×2 joints, error norm, torques
    for fig in drawn:
        assert _check(fig, 4) == set(COMPARED)
        texts = [t for t, _ in _legend_entries(fig)]
        assert not any(t.startswith("ptc-rlc") for t in texts)  # shown as "PTC-RLC"


def test_figure_suite_uses_the_palette(tmp_path):
    plan = figures.figure_plan("two-link", duration=0.3)
    results = {key: scn.with_params(duration=0.3).run() for key, scn in plan.runs.items()}
    checked = 0
    for spec in plan.figures:
        fig = spec.draw(results, tmp_path / f"{spec.name}.png", 60)
        if spec.name.endswith("10_tc_sweep"):  # one controller, Tc in shades of its colour
            colours = [c for _, c in _legend_entries(fig)]
            assert colours == palette.shades(palette.controller_colour("ptc-rlc"), 3)
            continue
        _check(fig, 1)
        checked += 1
    assert checked == len(plan.figures) - 1


def test_study_figure_uses_the_palette(tmp_path, monkeypatch):
    rows = [
        {
            "run": i,
            "controller": c,
            "Tc": tc,
            "seed": s,
            "status": "complete",
            "error": None,
            "e_at_Tc": 0.01 * (1 + i),
            "ss_rms": 0.02 * (1 + s),
            "t_end": 1.0,
        }
        for i, (c, tc, s) in enumerate(
            (c, tc, s) for c in ("ptc-rlc", "baseline", "ctpd") for tc in (1.0, 2.0) for s in (0, 1)
        )
    ]
    table = SweepTable(rows, ("controller", "Tc"), {"seeds": [0, 1]})
    captured = []
    from matplotlib.figure import Figure

    original = Figure.savefig
    monkeypatch.setattr(
        Figure, "savefig", lambda self, *a, **k: captured.append(self) or original(self, *a, **k)
    )
    plot_study(STUDIES["tc"], table, tmp_path / "study.png")
    (fig,) = captured
    assert _check(fig, 3) == {"ptc-rlc", "baseline", "ctpd"}
    texts = [t for t, _ in _legend_entries(fig)]
    assert "prototype (docs/algorithm.md §8)" in texts
    assert not any("ALGORITHM.md" in t for t in texts)


def test_benchmark_figure_uses_the_palette(tmp_path):
    plot = pytest.importorskip("ptc_ndof.viz.benchmark_plot")
    rows = [
        {
            "robot": r,
            "plant": "pinocchio",
            "controller": c,
            "status": "complete",
            "torque_tv": 10.0 * (i + 1),
            "ss_rms": 0.01 * (i + 1),
            "gains": "default",
        }
        for r in ("two-link", "panda")
        for i, c in enumerate(COMPARED)
    ]
    fig = plot.plot_benchmark(rows, tmp_path / "b.png")
    assert _check(fig, 4) == set(COMPARED)
