"""Shared fixtures: the BorealTC excerpt and a seeded generator."""

from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def borealtc_root() -> Path:
    """Two runs of each of five BorealTC terrains, 30 s each (CC0; see its README.md)."""
    return DATA / "borealtc-mini"


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240601)
