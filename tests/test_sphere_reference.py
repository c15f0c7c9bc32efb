"""Analytic references on the initial sphere (REFERENCES.md §1) and the spatial convergence rate."""

from __future__ import annotations

import math

import numpy as np
import pytest

from electrovesicle import load_preset
from electrovesicle.fem.problem import PhaseFieldProblem
from electrovesicle.model.config_io import apply_overrides
from electrovesicle.observe.observables import observe

K = 1e-19
R = 1e-5
B_OVER_R = 0.05


def sphere_state(h: float, c0: float):
    config = apply_overrides(load_preset("cell-case1"), [f"mesh.h={h}", f"membrane.c0={c0}"])
    problem = PhaseFieldProblem(config)
    u = problem.initial_state()
    return problem, u


def helfrich_sphere(c0: float) -> float:
    """(k/2)(2/R - c0)^2 4 pi R^2 (REFERENCES.md §1)."""
    return K / 2 * (2 / R - c0) ** 2 * 4 * math.pi * R**2


@pytest.mark.parametrize(("c0", "expected_ratio"), [(0.0, 1.0), (-2.4e5, 4.84)])
def test_bending_energy_of_sphere(c0, expected_ratio):
    """F_bm = 8 pi k (c0 = 0) and 4.84 * 8 pi k (Cell c0) within 1 % at b/R = 0.05, h = 0.375 um."""
    assert helfrich_sphere(c0) / (8 * math.pi * K) == pytest.approx(expected_ratio, rel=1e-12)
    problem, u = sphere_state(3.75e-7, c0)
    energy = problem.functionals(u).bending_energy
    assert abs(energy / helfrich_sphere(c0) - 1) < 0.01


def test_volume_functional_matches_diffuse_formula():
    """V_pf = (4/3) pi R^3 (1 + (pi^2/2)(b/R)^2) for the tanh profile (eq 25)."""
    problem, u = sphere_state(7.5e-7, 0.0)
    expected = 4 / 3 * math.pi * R**3 * (1 + math.pi**2 / 2 * B_OVER_R**2)
    assert problem.functionals(u).volume == pytest.approx(expected, rel=1e-4)


def test_area_functional_and_contour_geometry():
    """Area eq (26) within 3 (b/R)^2; the C = 0 contour gives 4 pi R^2 and (4/3) pi R^3."""
    problem, u = sphere_state(3.75e-7, 0.0)
    area = problem.functionals(u).area
    assert abs(area / (4 * math.pi * R**2) - 1) < 3 * B_OVER_R**2
    values = observe(problem, u).values
    assert values["area_m2"] == pytest.approx(4 * math.pi * R**2, rel=2e-3)
    assert values["volume_m3"] == pytest.approx(4 / 3 * math.pi * R**3, rel=3e-3)
    assert values["aspect_ratio"] == pytest.approx(1.0, abs=5e-3)
    assert values["interface_width_m"] == pytest.approx(5e-7, rel=0.05)


def test_spatial_convergence_rate_of_sphere_energy():
    """Log-log fit of |F(h) - F(h_ref)| over h = 1, 0.75, 0.5 um (h_ref = 0.25 um): rate >= 2."""
    hs = np.array([1.0e-6, 0.75e-6, 0.5e-6])
    reference = sphere_state(2.5e-7, 0.0)
    f_ref = reference[0].functionals(reference[1]).bending_energy
    errors = []
    for h in hs:
        problem, u = sphere_state(h, 0.0)
        errors.append(abs(problem.functionals(u).bending_energy - f_ref))
    rate = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert rate >= 2.0, f"measured rate {rate:.2f}"
