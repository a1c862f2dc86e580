"""Release basics: one version everywhere, ``--version``, LICENSE in wheel and sdist."""

from __future__ import annotations

import importlib.metadata
import re
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest
import tomllib

import ptc_ndof
from ptc_ndof.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _pyproject() -> dict:
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)


def test_version_is_single_sourced():
    project = _pyproject()["project"]
    assert "version" not in project and "version" in project["dynamic"]
    attr = _pyproject()["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    assert attr == "ptc_ndof.support.version.__version__"  # re-exported as ptc_ndof.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+([.-]?(a|b|rc|dev|post)\d*)?", ptc_ndof.__version__)
    assert importlib.metadata.version("ptc-ndof") == ptc_ndof.__version__


def test_cli_version_prints_the_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"ptc-ndof {ptc_ndof.__version__}"


def test_module_version_flag():
    out = subprocess.run(
        [sys.executable, "-m", "ptc_ndof", "--version"],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    ).stdout
    assert out.strip() == f"ptc-ndof {ptc_ndof.__version__}"


def test_license_is_bsd3_and_declared_in_spdx():
    text = (ROOT / "LICENSE").read_text()
    assert "Redistribution and use in source and binary forms" in text
    assert "Neither the name of the copyright holder" in text  # the third clause
    project = _pyproject()["project"]
    assert project["license"] == "BSD-3-Clause"
    assert project["license-files"] == ["LICENSE"]


def test_changelog_has_the_current_version():
    text = (ROOT / "CHANGELOG.md").read_text()
    assert "## [Unreleased]" in text
    assert f"## [{ptc_ndof.__version__}]" in text


def test_docs_extra_and_dev_extra():
    extras = _pyproject()["project"]["optional-dependencies"]
    names = " ".join(extras["docs"])
    assert "mkdocs-material" in names and "mkdocstrings[python]" in names
    assert extras["dev"] == ["ptc-ndof[test,docs,lint]"]
    test = " ".join(extras["test"])
    for package in ("pytest", "hypothesis", "mujoco", "dask[distributed]", "ray"):
        assert package in test  # no optional engine or backend test is skipped in CI


def test_readme_install_command_is_what_ci_installs():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    assert 'pip install -e ".[dev]"' in readme.split("```")[1]  # the README's first command
    assert 'pip install -e ".[dev]"' in ci
    assert "mkdocs build --strict" in readme and "site/index.html" in readme
    for check in (
        "ruff check .",
        "ruff format --check .",
        "mypy src",
        "mkdocs build --strict",
        "python -m build",
        "python -m pytest",
    ):
        assert check in ci


@pytest.fixture(scope="module")
def dist(tmp_path_factory) -> Path:
    """Wheel and sdist built from this checkout (``python -m build``, about 10 s)."""
    pytest.importorskip("build")
    out = tmp_path_factory.mktemp("dist")
    proc = subprocess.run(
        [sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if proc.returncode != 0:
        pytest.fail(f"python -m build failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    return out


def test_wheel_has_license_typed_marker_and_urdfs(dist):
    (wheel,) = dist.glob(f"ptc_ndof-{ptc_ndof.__version__}-py3-none-any.whl")
    names = zipfile.ZipFile(wheel).namelist()
    info = f"ptc_ndof-{ptc_ndof.__version__}.dist-info"
    assert f"{info}/licenses/LICENSE" in names
    assert "ptc_ndof/py.typed" in names
    assert "ptc_ndof/data/two_link_planar.urdf" in names
    meta = zipfile.ZipFile(wheel).read(f"{info}/METADATA").decode()
    assert "License-Expression: BSD-3-Clause" in meta
    assert f"Version: {ptc_ndof.__version__}" in meta
    assert not any("__pycache__" in n or n.endswith((".nbi", ".nbc")) for n in names)


def test_sdist_has_license_and_changelog(dist):
    (sdist,) = dist.glob(f"ptc_ndof-{ptc_ndof.__version__}.tar.gz")
    with tarfile.open(sdist) as tar:
        names = tar.getnames()
    top = f"ptc_ndof-{ptc_ndof.__version__}"
    assert f"{top}/LICENSE" in names
    assert f"{top}/pyproject.toml" in names
    assert f"{top}/CHANGELOG.md" in names
