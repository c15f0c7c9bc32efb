"""Shape descriptors on analytic contours."""

from __future__ import annotations

import numpy as np
import pytest

from electrovesicle.fem.geometry import contour_geometry
from electrovesicle.observe.shape import describe_shape

R0 = 10.0


def _ellipse(a, c, z0=0.0, n=400):
    t = np.linspace(0.0, np.pi, n)
    return np.column_stack([a * np.sin(t), z0 + c * np.cos(t)])


def _stadium(radius, half_length, n=200):
    """Cylinder of the given radius and half length with hemispherical caps (top to bottom)."""
    t = np.linspace(0.0, np.pi / 2, n)
    cap = np.column_stack([radius * np.sin(t), half_length + radius * np.cos(t)])
    side = np.column_stack([np.full(n, radius), np.linspace(half_length, -half_length, n)])
    return np.vstack([cap, side[1:], (cap * [1, -1])[::-1][1:]])


def test_sphere():
    d = describe_shape(_ellipse(R0, R0), R0)
    assert d.shape_class == "sphere"
    assert d.flatness_top == pytest.approx(1.0, rel=0.05) and d.flatness_bottom == pytest.approx(1.0, rel=0.05)
    assert abs(d.asymmetry) < 1e-3


def test_prolate_oblate_drum_cylinder():
    assert describe_shape(_ellipse(8.0, 13.0), R0).shape_class == "prolate"
    assert describe_shape(_ellipse(12.0, 7.0), R0).shape_class == "oblate"
    assert describe_shape(_stadium(5.0, 15.0), R0).shape_class == "cylinder"
    t = np.linspace(0, np.pi, 4000)
    superellipse = np.column_stack([12 * np.abs(np.sin(t)) ** 0.5, 6 * np.sign(np.cos(t)) * np.abs(np.cos(t)) ** 0.5])
    drum = describe_shape(superellipse, R0)
    assert drum.shape_class == "drum" and drum.flatness_top < 0.3 and drum.flatness_bottom < 0.3


def test_asymmetric_and_geometry_agree():
    """A shape flattened below: top and bottom half volumes differ."""
    t = np.linspace(0, np.pi, 600)
    c = np.where(np.cos(t) > 0, 10.0, 5.0)
    pts = np.column_stack([10 * np.sin(t), c * np.cos(t)])
    d = describe_shape(pts, R0)
    assert d.shape_class == "asymmetric" and abs(d.asymmetry) > 0.05
    assert d.flatness_bottom < d.flatness_top
    geo = contour_geometry(pts)
    assert geo.aspect_ratio == pytest.approx(d.aspect_ratio)
