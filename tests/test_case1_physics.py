"""Slow physics checks: Case I relaxation invariants on the coarse mesh (REFERENCES.md §1)."""

from __future__ import annotations

import numpy as np
import pytest

from electrovesicle import run
from electrovesicle.model.config_io import apply_overrides

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def case1_coarse():
    from conftest import COARSE

    from electrovesicle import load_preset

    return run(apply_overrides(load_preset("cell-case1"), COARSE))


def _column(result, key):
    return np.array([row[key] for row in result.history])


def test_reaches_equilibrium(case1_coarse):
    assert case1_coarse.converged and case1_coarse.status == "equilibrium"


def test_area_functional_is_held(case1_coarse):
    area = _column(case1_coarse, "area_functional_m2")
    assert np.max(np.abs(area / area[0] - 1)) <= 1e-4


def test_volume_functional_is_held(case1_coarse):
    volume = _column(case1_coarse, "volume_functional_m3")
    assert np.max(np.abs(volume / volume[0] - 1)) <= 1e-6


def test_bending_energy_never_increases(case1_coarse):
    energy = _column(case1_coarse, "bending_energy_J")
    increase = np.max(np.diff(energy) / energy[:-1])
    assert increase <= 1e-10, f"largest relative increase {increase:.2e}"
