"""Figures a reviewer accepts: legends outside the data, the clipped torque range said on its
axis, benchmark labels that do not overlap, robot names (not paths) in titles, and a meshcat
ghost whose colour differs from every link's."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from ptc_ndof import Scenario
from ptc_ndof.model.registry import shipped_path
from ptc_ndof.viz import plots
from ptc_ndof.viz.benchmark_plot import plot_benchmark
from ptc_ndof.viz.meshcat_geometry import GHOST_CHOICES, ghost_rgba, skeleton_geometry
from ptc_ndof.viz.parts import robot_title

pytest.importorskip("matplotlib")


@pytest.fixture(scope="module")
def runs() -> dict:
    base = Scenario(duration=0.6, Tc=0.5, plant={"torque_limit": 30.0})
    return {"ptc-rlc": base.run(), "ntsmc": base.with_params(controller="ntsmc").run()}


def _outside(fig, ax) -> bool:
    """True when the axes' legend does not cover the axes' data area."""
    fig.draw_without_rendering()
    legend, box = ax.get_legend().get_window_extent(), ax.get_window_extent()
    return legend.x0 >= box.x1 or legend.y1 <= box.y0 or legend.y0 >= box.y1


def test_legends_sit_outside_the_data(runs):
    fig = plots.plot_tracking(runs, "joint1")
    assert _outside(fig, fig.axes[0])
    fig = plots.plot_error_norm(runs)
    assert _outside(fig, fig.axes[0])
    fig = plots.plot_joint_error(runs, 1)
    assert _outside(fig, fig.axes[0])


def test_torque_figure_shows_saturation_and_says_where_it_clips(runs):
    fig = plots.plot_torques(runs, clip_percentile=90.0)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "effort limit" in labels and "commanded (clipped)" in labels
    ptc = next(text for text in labels if text.startswith("PTC-RLC"))
    assert "commanded, 30 applied" in ptc
    assert "clipped; peak" in fig.axes[0].get_ylabel()  # the y range cut a peak off
    full = plots.plot_torques(runs, clip_percentile=None)
    assert "clipped" not in full.axes[0].get_ylabel()
    limits = [ln.get_ydata()[0] for ln in full.axes[0].get_lines() if ln.get_linestyle() == "-."]
    assert sorted(set(limits)) == [-30.0, 30.0]


def test_joints_are_chosen_by_urdf_name(runs):
    by_name = plots.plot_torques(runs, joints=["joint2"])
    assert len(by_name.axes) == 2 and "joint2" in by_name.axes[0].get_ylabel()
    with pytest.raises(Exception, match="did you mean 'joint2'"):
        plots.plot_tracking(runs, "joint_2")


def _boxes(fig) -> list:
    fig.draw_without_rendering()
    return [
        text.get_window_extent()
        for ax in fig.axes
        for text in ax.texts
        if text.get_text() and not text.get_text().startswith("\n")
    ]


def test_benchmark_labels_do_not_overlap():
    # the UR5 panel of the README's figure, where the Baseline and PTSMC labels collided
    points = {
        "ptc-rlc": (27.0, 2.3e-3),
        "baseline": (55.0, 0.58),
        "ptsmc": (50.0, 0.55),
        "ctpd": (25.0, 0.23),
        "ctpid": (25.0, 0.09),
        "slotine-li": (25.0, 0.031),
        "ntsmc": (1.6e5, 0.038),
    }
    rows = [
        {
            "robot": "ur5",
            "plant": "pinocchio",
            "reference": "sine",
            "controller": name,
            "gains": "default",
            "status": "complete",
            "torque_tv": tv,
            "ss_rms": rms,
        }
        for name, (tv, rms) in points.items()
    ]
    boxes = _boxes(plot_benchmark(rows))
    assert len(boxes) == len(points)
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert not a.overlaps(b)


def test_titles_name_the_robot_not_its_path(runs, tmp_path):
    path = str(shipped_path("two-link"))
    assert robot_title(path) == "two_link_planar"
    assert robot_title("panda") == "panda"
    run = Scenario(robot=path, duration=0.05).run()
    title = run.plot().get_suptitle()
    assert "two_link_planar" in title and "/" not in title


def test_ghost_colour_differs_from_every_link_colour():
    model = pin.buildSampleModelManipulator()
    visual = skeleton_geometry(model)
    for obj in visual.geometryObjects:  # links painted in the colours a ghost could take
        obj.meshColor = np.array(GHOST_CHOICES[0])
    rgba = ghost_rgba(visual)
    links = np.array([obj.meshColor[:3] for obj in visual.geometryObjects])
    assert rgba != GHOST_CHOICES[0]
    assert np.min(np.linalg.norm(links - np.array(rgba[:3]), axis=1)) > 0.5
    skeleton = np.array([obj.meshColor[:3] for obj in skeleton_geometry(model).geometryObjects])
    gap = np.min(np.linalg.norm(skeleton - np.array(ghost_rgba(None)[:3]), axis=1))
    assert gap > 0.5  # beside the default skeleton too
