"""Names as users write them: controller and robot names in any case with the display names as
aliases, "did you mean" for a misspelt keyword saying what kind of name it would be, and the
robot list with every fixed-base example-robot-data arm and its DOF."""

from __future__ import annotations

import pytest

import ptc_ndof
from ptc_ndof import Scenario
from ptc_ndof.cli import main
from ptc_ndof.controllers import CONTROLLERS, controller_class
from ptc_ndof.errors import ParameterError, UnknownNameError
from ptc_ndof.model.loading import robot_dofs, robot_name
from ptc_ndof.support.suggest import closest, did_you_mean


@pytest.mark.parametrize(
    ("given", "name"),
    [
        ("CT-PD", "ctpd"),
        ("Slotine–Li", "slotine-li"),  # an en dash, as the README prints it
        ("Slotine-Li", "slotine-li"),
        ("slotine_li", "slotine-li"),
        ("CT-PID", "ctpid"),
        ("PTC-RLC", "ptc-rlc"),
        ("Baseline", "baseline"),
        ("NTSMC", "ntsmc"),
    ],
)
def test_controller_names_in_any_spelling(given, name):
    assert controller_class(given) is CONTROLLERS[name]
    assert Scenario(controller=given).controller == name  # the registry name is recorded


def test_unknown_controller_lists_names_and_display_names():
    with pytest.raises(UnknownNameError, match=r"known: ptc-rlc.*display names: PTC-RLC"):
        controller_class("pid")


def test_robot_names_in_any_case():
    assert robot_name("UR5") == "ur5" and robot_name("Panda") == "panda"
    assert robot_name("CHAIN:3") == "chain:3" and robot_name("Two-Link") == "two-link"
    assert robot_name("robots/My_Arm.urdf") == "robots/My_Arm.urdf"  # paths keep their case
    panda = ptc_ndof.load_robot("Panda")
    assert panda.nv == 7  # the default locks of "panda" apply (the fingers)
    assert Scenario(robot="UR5").robot == "ur5"


def test_run_ur5_with_ct_pd_by_display_names():
    result = ptc_ndof.run(robot="UR5", controller="CT-PD", duration=1)
    assert result.meta["robot"] == "ur5" and result.meta["controller"] == "ctpd"
    assert result.meta["status"] == "complete" and len(result) == 1000


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"duraton": 1}, "'duraton': did you mean 'duration' (a scenario field)?"),
        ({"tc": 1.0}, "did you mean 'Tc' (a scenario field)?"),
        ({"kk": 3.0}, "did you mean 'k' (a gain of ptc-rlc (PTCParams))?"),
        ({"noise_q": 1e-3}, "'noise_q' is a plant option (pass plant={...})"),
        ({"plant": {"torque_limt": 5.0}}, "did you mean 'torque_limit' (a plant option"),
        ({"plant": {"k": 5.0}}, "'k' is a gain of ptc-rlc"),
        ({"controller": "ctpd", "k": 5.0}, "its gains are backend, dt, kd, kp"),
    ],
)
def test_misspelt_keywords_get_a_suggestion_and_their_kind(kwargs, words):
    with pytest.raises(ParameterError) as info:
        ptc_ndof.run(duration=0.01, **kwargs)
    assert words in str(info.value)


def test_a_scenario_with_a_misspelt_gain_is_refused_before_the_world_is_built():
    scenario = Scenario(robot="no-such-robot-file.urdf", controller_params={"eta_aa": 1.0})
    with pytest.raises(ParameterError, match="did you mean 'eta_a'"):
        scenario.build()  # the gain is checked first, the missing URDF never read


def test_suggestions_prefer_an_exact_name_of_another_kind():
    kinds = {"a scenario field": ["duration", "Tc"], "a gain": ["k", "Tc"]}
    assert closest("Tc", kinds) == ("Tc", "a scenario field")
    assert did_you_mean("duration", {"a gain": ["k"], "a field": ["duration"]}) == (
        "'duration' is a field"
    )
    assert did_you_mean("xyzzy", kinds) == ""


def test_robot_list_has_every_fixed_base_example_robot_data_arm_with_its_dof():
    dofs = robot_dofs()
    assert dofs["kinova"] == (6, 0, 9)  # continuous joints
    assert dofs["panda"] == (7, 2, 9)  # the fingers locked by default
    assert dofs["two-link"] == (2, 0, 2) and dofs["ur3"][0] == 6
    assert "talos" not in dofs and "go1" not in dofs  # floating bases are not listed


def test_cli_robots_and_the_unknown_robot_error(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    assert any(line.split()[:3] == ["kinova", "6", "DOF"] for line in out.splitlines())
    assert "panda            7 DOF (+2 locked)" in out
    with pytest.raises(UnknownNameError) as info:
        ptc_ndof.load_robot("pandaa")
    text = str(info.value)
    assert "(did you mean 'panda'?)" in text
    assert "Any fixed-base example-robot-data arm works too (e.g. kinova" in text
