"""result.py: labelled signals. q in joint angles on every arm (continuous joints too), the
configuration kept as q_config, selection by joint name, len, the wide DataFrame, the applied
torque after delay and saturation, format-1 files still loading, and plot(ax=, joints=)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof import Result, Scenario
from ptc_ndof.errors import UnknownJointError
from ptc_ndof.simulation import metrics


@pytest.fixture(scope="module")
def kinova() -> Result:
    return Scenario(robot="kinova", duration=0.2).run()  # continuous joints: nq 9, nv 6


@pytest.fixture(scope="module")
def limited() -> Result:
    """The paper's case with a 20 N·m torque limit: the law asks for more than that."""
    return Scenario(duration=0.5, plant={"torque_limit": 20.0}).run()


def test_q_is_in_the_references_coordinates_on_an_arm_with_continuous_joints(kinova):
    assert kinova.q.shape == kinova.q_ref.shape == kinova.v.shape == kinova.e1.shape
    assert kinova.q_config.shape == (len(kinova), 9)
    # ideal sensors: the angle the controller measured is the true one
    np.testing.assert_allclose(kinova.q, kinova.q_ref - kinova.e1, atol=1e-9)
    robot = ptc_ndof.load_robot("kinova")
    np.testing.assert_allclose(robot.angles_to_q(kinova.q), kinova.q_config, atol=1e-12)


def test_q_to_angles_keeps_the_turns_of_a_continuous_joint():
    robot = ptc_ndof.load_robot("kinova")
    t = np.linspace(0.0, 1.0, 200)
    angles = np.outer(t, np.linspace(-9.0, 9.0, robot.nv))  # up to ±9 rad: several turns
    q = robot.angles_to_q(angles)
    np.testing.assert_allclose(robot.q_to_angles(q, near=angles + 0.5), angles, atol=1e-12)
    np.testing.assert_allclose(robot.q_to_angles(q), angles, atol=1e-12)  # unwrapped in t


def test_on_a_euclidean_arm_q_is_the_configuration(limited):
    assert limited.q_config is limited.q


def test_joint_names_selection_and_len(kinova):
    names = kinova.joint_names
    assert names == kinova.meta["joint_names"] and len(names) == 6
    first = kinova[names[0]]
    assert first.name == names[0] and first.index == 0 and len(first) == len(kinova)
    for signal in ("q", "q_ref", "v", "e1", "tau", "tau_applied"):
        np.testing.assert_array_equal(getattr(first, signal), getattr(kinova, signal)[:, 0])
    assert len(kinova) == kinova.t.size == 200
    with pytest.raises(UnknownJointError, match=rf"did you mean '{names[1]}'"):
        kinova[names[1].replace("joint", "jiont")]
    with pytest.raises(KeyError):  # a KeyError, as a mapping's
        kinova["elbow"]
    with pytest.raises(TypeError, match="joint name"):
        kinova[0]  # type: ignore[index]
    with pytest.raises(TypeError):
        iter(kinova)  # len counts samples, [] takes names: no ambiguous iteration


def test_wide_data_frame_has_one_row_per_sample(kinova):
    pytest.importorskip("pandas")
    wide = kinova.to_pandas(wide=True)
    name = kinova.joint_names[2]
    assert wide.shape[0] == len(kinova) and wide.index.name == "t"
    np.testing.assert_array_equal(wide["q", name].to_numpy(), kinova.q[:, 2])
    np.testing.assert_array_equal(wide["tau_applied"].to_numpy(), kinova.tau_applied)
    np.testing.assert_array_equal(wide["J_hat"].to_numpy(), kinova.J_hat)
    assert list(wide["e1"].columns) == kinova.joint_names
    long = kinova.to_pandas()
    assert long.shape[0] == len(kinova) * kinova.n
    np.testing.assert_array_equal(long["q"].to_numpy(), kinova.q.reshape(-1))


def test_applied_torque_shows_the_limit_the_command_broke(limited):
    assert np.max(np.abs(limited.tau)) > 20.0  # the law asked for more
    assert np.max(np.abs(limited.tau_applied)) == pytest.approx(20.0, abs=1e-12)
    np.testing.assert_array_equal(limited.tau_applied, np.clip(limited.tau, -20.0, 20.0))
    values = metrics.summary(limited)
    assert values["peak_torque"] > 20.0 and values["peak_torque_applied"] == pytest.approx(20.0)


def test_applied_torque_is_the_delayed_command():
    r = Scenario(duration=0.05, plant={"delay_steps": 3}).run()
    np.testing.assert_array_equal(r.tau_applied[:3], 0.0)  # nothing received yet
    np.testing.assert_array_equal(r.tau_applied[3:], r.tau[:-3])


def test_save_load_keeps_the_configuration_and_the_applied_torque(kinova, limited, tmp_path):
    for name, result in (("kinova", kinova), ("limited", limited)):
        back = Result.load(result.save(tmp_path / f"{name}.npz"))
        assert back.equals(result)
        np.testing.assert_array_equal(back.q_config, result.q_config)
        np.testing.assert_array_equal(back.tau_applied, result.tau_applied)


def test_a_format_1_file_still_loads(kinova, tmp_path):
    """Format 1 stored the configuration as q and no applied torque."""
    path = tmp_path / "old.npz"
    old = {
        name: getattr(kinova, name)
        for name in ("t", "v", "tau", "q_ref", "v_ref", "e1", "s", "l_hat", "J_hat", "bellman")
    }
    np.savez_compressed(
        path,
        __format__=np.array("ptc_ndof.Result/1"),
        __meta__=np.array(json.dumps(kinova.meta, default=repr)),
        q=kinova.q_config,
        step_time=kinova.step_time,
        **old,
    )
    back = Result.load(path)
    np.testing.assert_array_equal(back.q_config, kinova.q_config)
    np.testing.assert_allclose(back.q, kinova.q, atol=1e-9)
    np.testing.assert_array_equal(back.tau_applied, kinova.tau)  # not logged: the command
    assert back.meta["tau_applied_logged"] is False


def test_plot_into_given_axes_overlays_runs_by_joint_name(limited):
    pytest.importorskip("matplotlib")
    other = Scenario(duration=0.5, controller="ctpd").run()
    name = limited.joint_names[1]
    fig = limited.plot(joints=[name], signal="e1")  # the quick look of one joint
    assert len(fig.axes) == 3  # that joint, ‖e1‖, torque
    ax = ptc_ndof.viz.plot_signal({"PTC-RLC": limited}, "e1", joints=[name]).axes[0]
    back = other.plot(ax=ax, joints=[name], signal="e1")
    assert back is ax.figure
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels == ["PTC-RLC", ptc_ndof.viz.palette.controller_label("ctpd")]
    np.testing.assert_array_equal(ax.get_lines()[1].get_ydata(), other.e1[:, 1])
    quick = limited.plot()
    legend = [t.get_text() for t in quick.axes[-1].get_legend().get_texts()]
    assert "effort limit" in legend and "commanded" in legend  # saturation is visible
