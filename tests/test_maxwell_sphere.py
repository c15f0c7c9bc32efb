"""Sphere in a DC/AC field: diffuse leaky-capacitive membrane vs the sharp interface (issue 6; validation.md §8).

Box of half-size 10 R, graded mesh (h = b/2 near the sphere), b = 0.5 and 0.25 um, Richardson extrapolation b -> 0
(the diffuse layer acts as a slightly larger sphere: first-order error in b). One module fixture solves all cases.
The references are the exact three-layer solution (REFERENCES.md §2) with complex admittivities
(test_maxwell_references.py), not the package's own sharp formulas.
"""

from __future__ import annotations

import ngsolve as ng
import numpy as np
import pytest
from ngsolve.meshes import MakeStructured2DMesh
from test_maxwell_references import three_layer, three_layer_t2, three_layer_transition_frequency
from test_potential import graded_nodes

from electrovesicle.fem.maxwell_potential import LeakyMedia, MaxwellPotentialSolver, sharp_sphere_coefficients
from electrovesicle.fem.maxwell_stress import (
    interface_traction,
    legendre_amplitudes,
    sharp_transition_frequency,
    tension_variation,
)
from electrovesicle.model.initial import sphere_distance, tanh_profile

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


# Richardson b -> 0 against the three-layer solution, measured (2026-12-15): TMV 0.55 %, 1.10 %, 0.94 %, 0.75 %;
# t2 +0.077 %, +1.55 %, +0.50 %, -1.91 % at DC, 100 kHz, 500 kHz, 2 MHz. Tolerances 2-5x these, except where the
# former tolerance was already closer (100 kHz and 2 MHz t2, 100 kHz TMV: kept, not loosened).
TMV_TOLERANCE = {0.0: 0.015, 1e5: 0.02, 5e5: 0.02, 2e6: 0.02}
T2_TOLERANCE = {0.0: 0.003, 1e5: 0.025, 5e5: 0.015, 2e6: 0.025}


@pytest.mark.parametrize("frequency", FREQUENCIES)
def test_sphere_tmv_against_sharp_complex_formula(solutions, frequency):
    """Pole TMV / (E0 R) vs the three-layer f: first order in b, extrapolated within TMV_TOLERANCE."""
    f_sharp = three_layer(CELL.with_frequency(frequency))[2]
    values = {b: solutions[b, frequency][0] for b in WIDTHS}
    errors = [abs(values[b] / f_sharp - 1) for b in WIDTHS]
    assert errors[1] < errors[0]  # b -> 0 trend
    assert abs(_richardson(values) / f_sharp - 1) < TMV_TOLERANCE[frequency], (values, f_sharp)


@pytest.mark.parametrize("frequency", FREQUENCIES)
def test_sphere_traction_p2_against_leaky_dielectric_theory(solutions, frequency):
    """P2 amplitude of the normal traction (Pa at E0 = 10 kV/m) vs the three-layer t2: extrapolated b -> 0 within
    T2_TOLERANCE."""
    t2_sharp = three_layer_t2(CELL.with_frequency(frequency), E0 * 1e6, R * 1e-6)
    values = {b: solutions[b, frequency][1] for b in WIDTHS}
    errors = [abs(values[b] / t2_sharp - 1) for b in WIDTHS]
    assert errors[1] < errors[0]
    assert abs(_richardson(values) / t2_sharp - 1) < T2_TOLERANCE[frequency], (values, t2_sharp)


def _with_tension(faces, theta):
    """The normal traction plus the pull -(2/R) delta gamma of the tension balancing the tangential traction."""
    radius = R * 1e-6
    gamma = tension_variation(faces.tangential, radius * theta, radius * np.sin(theta))
    return faces.traction - 2.0 / radius * gamma


def _three_layer_t2_with_tension(media):
    """three_layer_t2 plus the P2 pull of the balancing tension, with the three-layer A and D (model.md eq M11)."""
    A, D, _ = three_layer(media)
    c = 0.25 if media.omega > 0 else 0.5
    shear = np.real(media.eps_o * (1 - 2 * D) * np.conj(1 + D) - media.eps_i * abs(A) ** 2)
    return three_layer_t2(media, E0 * 1e6, R * 1e-6) + 2 * c * (E0 * 1e6) ** 2 * 2 / 3 * shear


# Richardson b -> 0 of the P2 traction with the tension's pull against the three-layer value, measured (2026-12-18)
# +0.08 %, +0.68 %, -0.66 %, +0.22 % of the DC t2 at DC, 100 kHz, 500 kHz, 2 MHz: tolerances about 2-3x these.
TENSION_T2_TOLERANCE = {0.0: 0.003, 1e5: 0.015, 5e5: 0.015, 2e6: 0.006}


@pytest.mark.parametrize("frequency", FREQUENCIES)
def test_sphere_traction_with_tension_against_theory(solutions, frequency):
    """With field.tangential_stress = "tension" the flow feels t_n - (div n) delta gamma; its P2 part tends to the
    sharp t2 - (2/3) tau-hat as b -> 0 (relative to the DC t2, since it crosses 0 near 350 kHz)."""
    theta = np.linspace(0.0, np.pi, 181)
    reference = _three_layer_t2_with_tension(CELL.with_frequency(frequency))
    scale = abs(three_layer_t2(CELL, E0 * 1e6, R * 1e-6))
    values = {b: legendre_amplitudes(theta, _with_tension(solutions[b, frequency][2], theta))[1] for b in WIDTHS}
    errors = [abs(values[b] - reference) / scale for b in WIDTHS]
    assert errors[1] < errors[0]
    assert abs(_richardson(values) - reference) / scale < TENSION_T2_TOLERANCE[frequency], (values, reference)


def test_sphere_traction_is_up_down_symmetric(solutions):
    """The traction is even in cos(theta) (the field reverses, the stress does not).

    Measured 5.8e-13 of the largest value (round-off on the up-down symmetric mesh); tolerance 1e-11, loose at
    round-off level because it depends on the linear solver's operation order."""
    for b in WIDTHS:
        t = solutions[b, 0.0][2].traction
        assert np.max(np.abs(t - t[::-1])) < 1e-11 * np.max(np.abs(t))


def _diffuse_t2(mesh, b, media, tension=False):
    theta = np.linspace(0.0, np.pi, 181)
    points = np.c_[R * np.sin(theta), R * np.cos(theta)]
    normals = np.c_[np.sin(theta), np.cos(theta)]
    C = ng.GridFunction(ng.H1(mesh, order=2))
    C.Set(tanh_profile(sphere_distance(R, 0.0), b))
    phi = MaxwellPotentialSolver(mesh, HALF, media, b).solve(C, E0)
    faces = interface_traction(phi, mesh, points, normals, R * theta, b, media)
    return legendre_amplitudes(theta, _with_tension(faces, theta) if tension else faces.traction)[1]


def diffuse_transition_frequency(b, media, guess, tension=False):
    """Root of the diffuse t2(f) by the secant method in log f (h = b mesh), from guess / 1.25 and guess * 1.25."""
    mesh = graded_mesh(b, 11.0 + 6 * b)
    x = [np.log(guess / 1.25), np.log(guess * 1.25)]
    y = [_diffuse_t2(mesh, b, media.with_frequency(float(np.exp(v))), tension) for v in x]
    for _ in range(3):
        x.append(x[-1] - y[-1] * (x[-1] - x[-2]) / (y[-1] - y[-2]))
        y.append(_diffuse_t2(mesh, b, media.with_frequency(float(np.exp(x[-1]))), tension))
    assert abs(y[-1]) < 1e-3 * abs(y[0])
    return float(np.exp(x[-1]))


@pytest.mark.parametrize("ratio", [0.25, 0.1])
def test_prolate_oblate_transition_frequency_against_theory(ratio):
    """t2 changes sign at the root of the three-layer t2(f) (validation.md §9; 565.3 and 220.6 kHz).

    Diffuse roots at b = 0.5 and 0.25 um, Richardson b -> 0, measured (2026-12-15) +0.62 % (x = 0.25) and +0.40 %
    (x = 0.1) from the three-layer root: tolerance 1.5 %. The package's sharp root (the secant's start) is checked
    against the closed form (V9.1) as before and against the three-layer root in test_maxwell_references.py."""
    media = LeakyMedia(1.2 * ratio, 1.2, 6.4e-10, 6.4e-10, 3e-7, 4.4e-11, 5e-9)
    reference = three_layer_transition_frequency(media, R * 1e-6)
    f_sharp = sharp_transition_frequency(R * 1e-6, media)
    tau = media.charging_time(R * 1e-6)
    closed = (2 + ratio) / (2 * np.sqrt(1 - ratio**2)) / (2 * np.pi * tau)
    assert abs(f_sharp / closed - 1) < 0.015  # the closed form neglects Gm and eps / sigma
    roots = {b: diffuse_transition_frequency(b, media, f_sharp) for b in WIDTHS}
    extrapolated = 2 * roots[WIDTHS[1]] - roots[WIDTHS[0]]
    assert abs(roots[WIDTHS[1]] / reference - 1) < abs(roots[WIDTHS[0]] / reference - 1)
    assert abs(extrapolated / reference - 1) < 0.015, (roots, reference)


def test_the_transition_with_tension_tends_to_the_sharp_one():
    """With the tension's pull the diffuse root tends to the sharp root with tension (349.5 kHz at x = 0.25, within
    0.6 % of Vlahovska et al.'s closed form, test_maxwell_references.py) as b -> 0. Measured (2026-12-18): 344.5 and
    345.5 kHz at b = 0.5 and 0.25 um (-1.44 %, -1.15 %), Richardson 346.5 kHz (-0.85 %): tolerance 1.5 %."""
    media = LeakyMedia(0.3, 1.2, 6.4e-10, 6.4e-10, 3e-7, 4.4e-11, 5e-9)
    f_sharp = sharp_transition_frequency(R * 1e-6, media, tension=True)
    roots = {b: diffuse_transition_frequency(b, media, f_sharp, tension=True) for b in WIDTHS}
    extrapolated = 2 * roots[WIDTHS[1]] - roots[WIDTHS[0]]
    assert abs(roots[WIDTHS[1]] / f_sharp - 1) < abs(roots[WIDTHS[0]] / f_sharp - 1)
    assert abs(extrapolated / f_sharp - 1) < 0.015, (roots, f_sharp)


def test_membrane_charging_time_is_reproduced(solutions):
    """tau' = Im(f(0) / f(omega)) / omega at 100 kHz from the diffuse pole TMV vs the sharp tau_m / (1 + R Gm (...)).

    First order in b (+29 % at b = 0.5, +15 % at 0.25 um); extrapolated b -> 0 measured +0.15 %, tolerance 0.5 %."""
    omega = 2 * np.pi * 1e5
    sharp = (
        sharp_sphere_coefficients(R * 1e-6, CELL)[2] / sharp_sphere_coefficients(R * 1e-6, CELL.with_frequency(1e5))[2]
    )
    tau_sharp = sharp.imag / omega
    resistances = 1 / CELL.sigma_i + 1 / (2 * CELL.sigma_o)  # ohm m, 3.75 for the Cell set (model.md §12.2)
    tau_prime = CELL.charging_time(R * 1e-6) / (1 + R * 1e-6 * CELL.conductance * resistances)
    assert tau_sharp == pytest.approx(tau_prime, rel=1e-3)
    taus = {b: (solutions[b, 0.0][0] / solutions[b, 1e5][0]).imag / omega for b in WIDTHS}
    assert abs(taus[WIDTHS[1]] / tau_sharp - 1) < abs(taus[WIDTHS[0]] / tau_sharp - 1)
    assert abs(_richardson(taus) / tau_sharp - 1) < 0.005, (taus, tau_sharp)


def test_face_samples_across_the_axis_read_the_mirror_image():
    """phi is even in r, so a face sample at r < 0 is phi at |r| (not at r = 0): for phi = r^2, which the
    quadratic extrapolation to the face reproduces exactly, both faces of a membrane near the axis read phi(r0)
    and the transmembrane voltage vanishes (clamping to r = 0 gave a voltage of the order of r0^2)."""
    from electrovesicle.fem.mesh import BoxMesh
    from electrovesicle.model.config_io import load_preset

    mesh = BoxMesh(2.0, 2.0, 0.05).build()
    z = np.linspace(-0.5, 0.5, 5)
    points = np.column_stack([np.full_like(z, 0.1), z])
    normals = np.column_stack([np.ones_like(z), np.zeros_like(z)])
    media = LeakyMedia.from_config(load_preset("cell"))
    faces = interface_traction(ng.x * ng.x, mesh, points, normals, z - z[0], 0.2, media)
    assert np.max(np.abs(faces.tmv)) < 1e-12
