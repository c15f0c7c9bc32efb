"""Shared fixtures: coarse configurations that keep the suite within the CI budget."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from electrovesicle import load_preset  # noqa: E402
from electrovesicle.config_io import apply_overrides  # noqa: E402

COARSE = ["mesh.h=1.5e-6", "phase_field.b=7.5e-7"]
"""20 x 40 Q2 elements on the Cell box, b = 0.75 um."""
TINY = ["mesh.h=2.0e-6", "phase_field.b=1.0e-6", "time.dt0=1.0", "time.t_end=20.0", "output.every=2"]
"""15 x 30 elements and 20 s of simulated time: for end-to-end runs."""


@pytest.fixture(autouse=True)
def _strict_numpy():
    old = np.seterr(all="raise")
    yield
    np.seterr(**old)


@pytest.fixture
def tiny_config():
    return apply_overrides(load_preset("cell-case1"), TINY)


@pytest.fixture
def coarse_config():
    return apply_overrides(load_preset("cell-case1"), COARSE)
