"""Figures name the joints as the URDF does, every joint of a 7-DOF arm gets its torque panel,
and every panel has a y label (the zoom panels too)."""

from __future__ import annotations

import pytest

from ptc_ndof.scenario import Scenario
from ptc_ndof.viz import plots


@pytest.fixture(scope="module")
def panda_runs() -> dict:
    base = Scenario(robot="panda", duration=0.15, Tc=0.6)
    return {"PTC-RLC": base.run(), "NTSMC": base.with_params(controller="ntsmc").run()}


@pytest.fixture(scope="module")
def two_link_runs() -> dict:
    base = Scenario(duration=0.6, Tc=0.5)
    return {"ptc-rlc": base.run(), "baseline": base.with_params(controller="baseline").run()}


def _texts(fig) -> list[str]:
    out = [fig.get_suptitle()]
    for ax in fig.get_axes():
        out += [ax.get_ylabel(), ax.get_title()]
        legend = ax.get_legend()
        out += [t.get_text() for t in legend.get_texts()] if legend else []
    return out


def test_panda_torque_figure_shows_all_seven_joints_by_name(panda_runs):
    fig = plots.plot_torques(panda_runs)
    axes = fig.get_axes()
    names = [f"panda_joint{j}" for j in range(1, 8)]
    assert len(axes) == 2 * 7  # full run and zoom for every joint
    full, zoom = [ax.get_ylabel() for ax in axes[0::2]], [ax.get_ylabel() for ax in axes[1::2]]
    assert all(name in label for name, label in zip(names, full, strict=True))
    assert all(name in label and "N·m" in label for name, label in zip(names, zoom, strict=True))
    assert not any("τ1" in t or "joint 1" in t for t in _texts(fig))


def test_a_subset_of_joints_is_said_in_the_title(panda_runs):
    fig = plots.plot_torques(panda_runs, joints=[0, 3])
    assert len(fig.get_axes()) == 4
    title = fig.get_suptitle()
    assert "panda_joint1, panda_joint4" in title and "2 of 7 joints" in title


def test_tracking_and_error_figures_use_urdf_joint_names(two_link_runs):
    fig = plots.plot_tracking(two_link_runs, joint=1)
    texts = _texts(fig)
    assert fig.get_suptitle() == "Tracking of joint2"
    assert sum("joint2" in t for t in texts) >= 3  # title, angle and both error panels
    steady = fig.get_axes()[2]
    assert steady.get_ylabel() == "e1, joint2 [rad]"  # the zoomed panel has its y label
    legend = [t.get_text() for t in fig.get_axes()[0].get_legend().get_texts()]
    # registry names shown as labels; the Tc line of the error panel joins the one legend
    assert legend == ["reference", "PTC-RLC", "Baseline", "Tc = 0.5 s"]
    err = plots.plot_joint_error(two_link_runs, joint=0)
    assert err.get_axes()[0].get_ylabel() == "e1, joint1 [rad]"
    quick = plots.plot_result(two_link_runs["ptc-rlc"])
    torque_legend = [t.get_text() for t in quick.get_axes()[-1].get_legend().get_texts()]
    assert torque_legend == ["joint1", "joint2"]


def test_joint_name_falls_back_to_a_number(two_link_runs):
    res = two_link_runs["ptc-rlc"].truncated(10)
    res.meta.pop("joint_names")
    assert plots.joint_name(res, 1) == "joint 2"
    assert plots.joint_name(two_link_runs["ptc-rlc"], 1) == "joint2"


def test_second_run_of_a_controller_keeps_its_colour_dashed(two_link_runs):
    runs = {"Baseline": two_link_runs["baseline"], "Baseline (k = 40)": two_link_runs["baseline"]}
    lines = [
        ln
        for ln in plots.plot_error_norm(runs).get_axes()[0].get_lines()
        if not ln.get_label().startswith("Tc")
    ]
    assert [ln.get_color() for ln in lines] == ["#1f77b4", "#1f77b4"]
    assert [ln.get_linestyle() for ln in lines] == ["-", "--"]
