"""Shared fixtures: robots are loaded once per session (loading the Panda costs ~0.3 s)."""

from __future__ import annotations

import numpy as np
import pytest

import ptc_ndof


@pytest.fixture(scope="session")
def two_link() -> ptc_ndof.Robot:
    return ptc_ndof.load_robot("two-link")


@pytest.fixture(scope="session")
def panda() -> ptc_ndof.Robot:
    return ptc_ndof.load_robot("panda")


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
