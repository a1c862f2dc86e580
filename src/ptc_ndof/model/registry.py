"""The robot registry: shipped URDFs, example-robot-data arms, and each name's default case.

* :data:`SHIPPED`, :func:`shipped_path` and :func:`robots_dir`: the URDFs shipped with the
  package (they load without network access).
* :data:`EXAMPLE_ROBOT_DATA_ARMS`: the example-robot-data arms known to load offline.
* :class:`RobotCase`, :data:`CASES` and :func:`case_for`: what the library does by default
  with a named robot (its true plant, whether it is the paper's 2-DOF case...).
* :func:`available_robots`: every name with a one-line description.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ptc_ndof.errors import RobotLoadError, UnknownNameError
from ptc_ndof.model.generator import MAX_CHAIN_LINKS

__all__ = [
    "ARM_CASE",
    "CASES",
    "CHAIN_CASE",
    "EXAMPLE_ROBOT_DATA_ARMS",
    "PAPER_CASE",
    "SHIPPED",
    "RobotCase",
    "available_robots",
    "case_for",
    "robots_dir",
    "shipped_path",
]


@dataclass(frozen=True)
class RobotCase:
    """What the library does by default with a named robot (ask this, never the name).

    Attributes:
        plant: The default true plant: "paper" (:meth:`PlantParams.paper`), "arm"
            (:meth:`PlantParams.for_arm`) or "chain" (:meth:`PlantParams.for_chain`).
        paper_case: The paper's 2-DOF case: Table 1 gains untouched, the paper's sine
            reference q_d = [sin t, cos t], step target and initial state.
        q0: rad, default initial joint angles (None: reference(0) + 0.2 rad).
        step_target: rad, default target of the ``step`` reference (None: home ± 0.3 rad).
    """

    plant: str = "arm"
    paper_case: bool = False
    q0: tuple[float, ...] | None = None
    step_target: tuple[float, ...] | None = None


PAPER_CASE = RobotCase(plant="paper", paper_case=True, q0=(0.5, 0.5), step_target=(1.0, -0.5))
CHAIN_CASE = RobotCase(plant="chain")
ARM_CASE = RobotCase()

POINT_MASS_CASE = RobotCase(plant="paper", q0=(0.5, 0.5), step_target=(1.0, -0.5))
"""The point-mass two-link arm: the paper's 1 kg-scale plant (torque-unit friction and
sinusoid) and initial state, but not its Table 1 gains or sine (``paper_case`` is False)."""

CASES: dict[str, RobotCase] = {
    "two-link": PAPER_CASE,
    "chain-6": CHAIN_CASE,
    "two-link-point": POINT_MASS_CASE,
}
"""Registry names with a non-default :class:`RobotCase` (every other robot: ``ARM_CASE``)."""


def case_for(spec: str) -> RobotCase:
    """The :class:`RobotCase` of a robot spec (``chain:N`` specs are chains)."""
    if spec.startswith("chain:"):
        return CHAIN_CASE
    return CASES.get(spec, ARM_CASE)


SHIPPED: dict[str, str] = {
    "two-link": "two_link_planar.urdf",
    "chain-6": "chain_6.urdf",
    "two-link-point": "two_link_point_mass.urdf",
}
"""Shipped robot names -> file names in the ``robots/`` directory."""

_SHIPPED_DESCRIPTIONS: dict[str, str] = {
    "two-link": "Planar 2-link arm (the classic two-link benchmark)",
    "chain-6": "Generated 6-link 3-D chain, axes z/y alternating (same as chain:6)",
    "two-link-point": "Textbook planar 2-link arm with 1 kg point masses at the link ends "
    "(zero rotational inertia), Pinocchio engine only",
}

EXAMPLE_ROBOT_DATA_ARMS: tuple[str, ...] = (
    "panda",
    "ur5",
    "ur10",
    "ur3_limited",
    "z1",
    "xarm7",
    "talos_arm",
    "so100",
    "so101",
)
"""Fixed-base example-robot-data arms that load offline with nq == nv (checked with 5.0).

``so100`` / ``so101`` come with a free-flyer root in example-robot-data; their URDF is loaded
fixed-base. Left out: ``ur3`` (example-robot-data 5.0 maps it to the UR5 model; use
``ur3_limited``), ``kinova`` and the ``bravo7_*`` arms (continuous joints, so nq != nv).
"""

_ERD_DESCRIPTIONS: dict[str, str] = {
    "panda": "Franka Emika Panda: 7-DOF arm + 2 prismatic fingers (nq = 9), example-robot-data",
    "ur5": "Universal Robots UR5, 6-DOF, example-robot-data",
    "ur10": "Universal Robots UR10, 6-DOF, example-robot-data",
    "ur3_limited": "Universal Robots UR3, 6-DOF, joint range +-pi, example-robot-data",
    "z1": "Unitree Z1: 6-DOF arm + 1-DOF gripper (nq = 7), example-robot-data",
    "xarm7": "UFACTORY xArm7, 7-DOF, example-robot-data",
    "talos_arm": "PAL TALOS left arm: 6 arm joints + gripper (nq = 7), example-robot-data",
    "so100": "TheRobotStudio SO-100: low-cost 5-DOF arm + gripper (nq = 6), fixed base, "
    "example-robot-data",
    "so101": "TheRobotStudio SO-101: low-cost 5-DOF arm + gripper (nq = 6), fixed base, "
    "example-robot-data",
}


def robots_dir() -> Path:
    """Return the shipped-URDF directory: installed ``data/`` or the checkout's ``robots/``."""
    package = Path(__file__).resolve().parents[1]  # src/ptc_ndof/ (this is robots/registry.py)
    data = package / "data"
    return data if data.is_dir() else package.parents[1] / "robots"


def shipped_path(name: str) -> Path:
    """Path of the shipped URDF called ``name`` (a key of :data:`SHIPPED`).

    Raises:
        UnknownNameError: If ``name`` is not shipped (the message lists the shipped names).
        RobotLoadError: If the file is missing from the installation.
    """
    if name not in SHIPPED:
        raise UnknownNameError(
            f"unknown shipped robot {name!r}; shipped robots are: {', '.join(SHIPPED)} "
            "(see ptc_ndof.model.available_robots() for all names)"
        )
    path = robots_dir() / SHIPPED[name]
    if not path.is_file():
        raise RobotLoadError(
            f"shipped robot {name!r} should be at {path} but the file is missing; "
            "reinstall ptc_ndof or run from a complete source checkout"
        )
    return path


def available_robots() -> dict[str, str]:
    """Every robot name the package knows, mapped to a one-line description.

    Returns:
        Shipped names, example-robot-data arms and the ``"chain:N"`` pattern.
    """
    names = {name: _SHIPPED_DESCRIPTIONS[name] for name in SHIPPED}
    names.update({name: _ERD_DESCRIPTIONS[name] for name in EXAMPLE_ROBOT_DATA_ARMS})
    names["chain:N"] = (
        f"Generated N-link serial chain (1 <= N <= {MAX_CHAIN_LINKS}), axes "
        "alternating z/y; chain:N:planar for the vertical planar variant"
    )
    return names
