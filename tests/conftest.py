"""Shared fixtures: the Goland wing."""

from __future__ import annotations

import pytest

from aeroflut.config import read_yaml, wing_from_dict
from tests.helpers import CONFIGS


@pytest.fixture(scope="session")
def goland_raw() -> dict:
    return read_yaml(CONFIGS / "goland.yaml")


@pytest.fixture(scope="session")
def goland(goland_raw):
    return wing_from_dict(goland_raw)
