"""Sphere in a DC/AC field: diffuse leaky-capacitive membrane vs the sharp interface (issue 6; validation.md §8).

Box of half-size 10 R, graded mesh (h = b/2 near the sphere), b = 0.5 and 0.25 um, Richardson extrapolation b -> 0
(the diffuse layer acts as a slightly larger sphere: first-order error in b). One module fixture solves all cases.
"""

from __future__ import annotations

import ngsolve as ng
import numpy as np
import pytest
from ngsolve.meshes import MakeStructured2DMesh
from test_potential import graded_nodes

from electrovesicle.initial import sphere_distance, tanh_profile
from electrovesicle.maxwell_potential import LeakyMedia, MaxwellPotentialSolver, sharp_sphere_coefficients
from electrovesicle.maxwell_stress import interface_traction, legendre_amplitudes, sharp_sphere_traction

CELL = LeakyMedia(0.3, 1.2, 6.4e-10, 6.4e-10, 3e-7, 4.4e-11, 5e-9)
R, E0, HALF = 10.0, 0.01, 100.0  # um, V/um, um
FREQUENCIES = (0.0, 1e5, 5e5, 2e6)  # Hz: DC, below, near and above 1 / (2 pi tau_m) = 0.48 MHz
WIDTHS = (0.5, 0.25)

pytestmark = pytest.mark.slow


def graded_mesh(h, core, growth=1.3):
    rn = graded_nodes(core, h, HALF, growth)
    zh = graded_nodes(core, h, HALF, growth)
    zn = np.concatenate([-zh[::-1], zh[1:]])
    sr, sz = np.linspace(0, 1, len(rn)), np.linspace(0, 1, len(zn))
    return MakeStructured2DMesh(
        quads=True,
        nx=len(rn) - 1,
        ny=len(zn) - 1,
        mapping=lambda x, y: (float(np.interp(x, sr, rn)), float(np.interp(y, sz, zn))),
    )


@pytest.fixture(scope="module")
def solutions():
    theta = np.linspace(0.0, np.pi, 181)
    points = np.c_[R * np.sin(theta), R * np.cos(theta)]
    normals = np.c_[np.sin(theta), np.cos(theta)]
    out = {}
    for b in WIDTHS:
        mesh = graded_mesh(b / 2, 11.0 + 6 * b)
        C = ng.GridFunction(ng.H1(mesh, order=2))
        C.Set(tanh_profile(sphere_distance(R, 0.0), b))
        for f in FREQUENCIES:
            media = CELL.with_frequency(f)
            phi = MaxwellPotentialSolver(mesh, HALF, media, b).solve(C, E0)
            faces = interface_traction(phi, mesh, points, normals, R * theta, b, media)
            out[b, f] = (faces.tmv[0] / (E0 * R), legendre_amplitudes(theta, faces.traction)[1], faces)
    return out


def _richardson(values):
    return 2 * values[WIDTHS[1]] - values[WIDTHS[0]]


@pytest.mark.parametrize("frequency", FREQUENCIES)
def test_sphere_tmv_against_sharp_complex_formula(solutions, frequency):
    """Pole TMV / (E0 R) vs f = (3/2) / (1 + Y R (1/k_i + 1/(2 k_o))): first order in b, extrapolated within 2 %."""
    f_sharp = sharp_sphere_coefficients(R * 1e-6, CELL.with_frequency(frequency))[2]
    values = {b: solutions[b, frequency][0] for b in WIDTHS}
    errors = [abs(values[b] / f_sharp - 1) for b in WIDTHS]
    assert errors[1] < errors[0]  # b -> 0 trend
    assert abs(_richardson(values) / f_sharp - 1) < 0.02, (values, f_sharp)


@pytest.mark.parametrize("frequency", FREQUENCIES)
def test_sphere_traction_p2_against_leaky_dielectric_theory(solutions, frequency):
    """P2 amplitude of the normal traction (Pa at E0 = 10 kV/m) vs eq V8.4: extrapolated b -> 0 within 2.5 %."""
    t2_sharp = sharp_sphere_traction(R * 1e-6, E0 * 1e6, CELL.with_frequency(frequency))[1]
    values = {b: solutions[b, frequency][1] for b in WIDTHS}
    errors = [abs(values[b] / t2_sharp - 1) for b in WIDTHS]
    assert errors[1] < errors[0]
    assert abs(_richardson(values) / t2_sharp - 1) < 0.025, (values, t2_sharp)


def test_sphere_traction_is_up_down_symmetric(solutions):
    """The traction is even in cos(theta) (the field reverses, the stress does not)."""
    for b in WIDTHS:
        t = solutions[b, 0.0][2].traction
        assert np.max(np.abs(t - t[::-1])) < 1e-3 * np.max(np.abs(t))
