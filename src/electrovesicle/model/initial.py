"""Initial shapes as signed-distance functions (paper eq 50), in solver units.

Each function returns an NGSolve coefficient function of (r, z) = (x, y) whose zero set is the
initial membrane, negative inside. C0 = tanh(d / (sqrt2 b)) follows (eq 50, the consistent
reading of eq 12; see docs/model.md).
"""

from __future__ import annotations

import math
from typing import Any

import ngsolve as ng
from scipy.optimize import brentq

__all__ = ["sphere_distance", "spheroid_axes", "spheroid_distance", "tanh_profile"]


def tanh_profile(distance: Any, b: float) -> Any:
    """C = tanh(d / (sqrt2 b)) (eq 50), written with exp for NGSolve (no tanh there)."""
    s = distance / (math.sqrt(2.0) * b)
    s = ng.IfPos(s - 30.0, 30.0, ng.IfPos(-30.0 - s, -30.0, s))
    return (1.0 - ng.exp(-2.0 * s)) / (1.0 + ng.exp(-2.0 * s))


def sphere_distance(R0: float, z0: float) -> Any:
    """Signed distance to the sphere of radius R0 centred on the axis at z0."""
    return ng.sqrt(ng.x * ng.x + (ng.y - z0) ** 2) - R0


def _spheroid_area(a: float, c: float) -> float:
    """Area of the spheroid with equatorial semi-axis a and polar semi-axis c."""
    if abs(c - a) < 1e-12 * a:
        return 4.0 * math.pi * a * a
    if c > a:
        e = math.sqrt(1.0 - (a / c) ** 2)
        return 2.0 * math.pi * a * a * (1.0 + c / (a * e) * math.asin(e))
    e = math.sqrt(1.0 - (c / a) ** 2)
    return 2.0 * math.pi * a * a * (1.0 + (1.0 - e * e) / e * math.atanh(e))


def reduced_volume(a: float, c: float) -> float:
    """v = 6 sqrt(pi) V / A^(3/2) of a spheroid."""
    return 6.0 * math.sqrt(math.pi) * (4.0 / 3.0 * math.pi * a * a * c) / _spheroid_area(a, c) ** 1.5


def spheroid_axes(R0: float, v: float, prolate: bool) -> tuple[float, float]:
    """Semi-axes (a, c) of the spheroid of area 4 pi R0^2 and reduced volume v.

    Args:
        R0: radius of the sphere of the same area.
        v: reduced volume in (0, 1).
        prolate: c > a if true, else c < a.

    Returns:
        (a, c): equatorial and polar semi-axes.
    """
    if v >= 1.0:
        return R0, R0

    def shape(ratio: float) -> tuple[float, float]:
        a = 1.0
        c = ratio if prolate else 1.0 / ratio
        scale = math.sqrt(4.0 * math.pi * R0 * R0 / _spheroid_area(a, c))
        return a * scale, c * scale

    ratio = brentq(lambda q: reduced_volume(*shape(q)) - v, 1.0 + 1e-9, 1e4)
    return shape(ratio)


def spheroid_distance(a: float, c: float, z0: float) -> Any:
    """First-order signed distance F / |grad F| to the spheroid, F = sqrt((r/a)^2 + (z/c)^2) - 1.

    Exact to first order at the surface; the profile away from it relaxes in the first steps.
    """
    r, z = ng.x, ng.y - z0
    rho = ng.sqrt((r / a) ** 2 + (z / c) ** 2) + 1e-12
    grad_norm = ng.sqrt((r / (a * a)) ** 2 + (z / (c * c)) ** 2) / rho + 1e-12
    return (rho - 1.0) / grad_norm
