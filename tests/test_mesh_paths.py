"""Mesh paths stay in their package: a ``package://`` or relative mesh path that climbs out of
its package folder, or a file that is no mesh, is refused before any mesh is read (and so
never reaches the HTML page of ``view --html``)."""

from __future__ import annotations

import os

import pytest
from test_cli_package_dir import STL, URDF

from ptc_ndof import load_robot
from ptc_ndof.cli import main
from ptc_ndof.errors import URDFError
from ptc_ndof.model.robot import Robot

SECRET = "solid secret-content-123\nendsolid secret-content-123\n"


@pytest.fixture()
def tree(tmp_path):
    """<tmp>/root/mypkg/meshes/box.stl, <tmp>/secret/file.stl and <tmp>/urdf/."""
    meshes = tmp_path / "root" / "mypkg" / "meshes"
    meshes.mkdir(parents=True)
    (meshes / "box.stl").write_text(STL)
    (tmp_path / "secret").mkdir()
    (tmp_path / "secret" / "file.stl").write_text(SECRET)
    (tmp_path / "urdf").mkdir()
    return tmp_path


def _urdf(tree, mesh: str):
    path = tree / "urdf" / "arm.urdf"
    path.write_text(URDF.replace("package://mypkg/meshes/box.stl", mesh))
    return path


@pytest.mark.parametrize(
    ("mesh", "fragment"),
    [
        ("package://../../secret/file.stl", "resolves outside its package folder"),
        ("package://mypkg/../../secret/file.stl", "resolves outside its package folder"),
        ("package://mypkg/meshes/../../../secret/file.stl", "outside its package folder"),
        ("../secret/file.stl", "resolves outside the package folders"),
        ("/etc/passwd", "is not a mesh file"),
        ("file:///etc/passwd", "is not a mesh file"),
        ("package://mypkg/meshes/box.txt", "is not a mesh file"),
        ("http://example.com/box.stl", "uses the scheme http://"),
    ],
)
def test_an_escaping_or_foreign_mesh_path_is_refused(tree, mesh, fragment) -> None:
    with pytest.raises(URDFError, match=fragment) as info:
        Robot.from_urdf(_urdf(tree, mesh), package_dirs=[str(tree / "root")])
    assert "\n" not in str(info.value) and len(str(info.value)) < 500


def test_a_link_to_a_file_that_is_no_mesh_is_refused(tree) -> None:
    os.symlink("/etc/passwd", tree / "root" / "mypkg" / "meshes" / "evil.stl")
    with pytest.raises(URDFError, match="which is not a mesh file"):
        Robot.from_urdf(
            _urdf(tree, "package://mypkg/meshes/evil.stl"), package_dirs=[str(tree / "root")]
        )


def test_meshes_inside_their_package_still_load(tree) -> None:
    robot = Robot.from_urdf(
        _urdf(tree, "package://mypkg/meshes/box.stl"), package_dirs=[str(tree / "root")]
    )
    assert robot.visual_model is not None and robot.visual_model.ngeoms == 1
    inside = tree / "urdf" / "meshes"
    inside.mkdir()
    (inside / "box.stl").write_text(STL)
    relative = Robot.from_urdf(_urdf(tree, "meshes/box.stl"))  # beside the URDF
    assert relative.visual_model is not None and relative.visual_model.ngeoms == 1


def test_shipped_and_example_robot_data_arms_keep_their_meshes() -> None:
    panda = load_robot("panda")
    assert panda.visual_model is not None and panda.visual_model.ngeoms > 0


def test_view_html_refuses_and_embeds_nothing(tree, capsys) -> None:
    urdf = _urdf(tree, "package://../../secret/file.stl")
    html = tree / "view.html"
    argv = ["view", "--robot", str(urdf), "--package-dir", str(tree / "root"), "--html"]
    assert main([*argv, str(html), "--duration", "0.05", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "outside its package folder" in err[0]
    assert not html.exists()
