"""Moving a state between two meshes of the same box: nodal P2 interpolation, then the held quantities restored.

A P2 (H1, order 2) field on triangles is fixed by its values at the vertices and edge midpoints: NGSolve's vertex
dofs are the vertex values and the edge dof is (f(midpoint) - mean of the two vertex values) / beta, with beta the
edge bubble's midpoint value. So one vectorized point location of the new mesh's nodes in the old mesh and one
evaluation of all fields there moves every level of a state (C, P, phi, S of the current state and the BDF
history) at once; 10-30x faster than ``GridFunction.Set`` across meshes, which locates every integration point.

C itself is not what is interpolated. Across the interface C is a tanh of width b, so a P2 interpolant of C errs by
~(h/b)^3 between nodes, and re-sampling it at new nodes turns that error into nodal noise whose discrete Laplacian
(in P, eq 32) is amplified by 1/h^2: one transfer at b/6 raised the sphere's F_bm by 1.5 %. The profile's argument
psi = artanh C (C = tanh psi) is instead nearly linear across the interface (psi = d / (sqrt2 b) for the tanh
profile of eq 20, whatever the shape; a thinned profile only changes its slope), so its interpolant errs by
~h^3 / (b R^2). The transfer therefore builds the old mesh's P2 interpolant of psi from the old nodal values of C,
evaluates it at the new nodes and takes tanh. Where |C| is within CLIP of 1 psi is clipped, and the remainder
C - tanh(psi) (zero except there) is interpolated as it is.

The interpolation moves the volume functional by ~1e-6 and the area functional by ~1e-4 relative. Both are held
by the flow (eq 28), so each transferred level gets them back exactly: C + s (1 - C^2) + e C (1 - C^2), with the
two scalars solved from the (linear) volume and (quadratic) area conditions. (1 - C^2) changes the volume and
C (1 - C^2), odd across the interface, mostly the area; both vanish away from the interface.
"""

from __future__ import annotations

from dataclasses import dataclass

import ngsolve as ng
import numpy as np

from . import forms

__all__ = ["NodalP2", "nodal_p2", "profile_argument", "profile_from_argument", "restore_constraints"]

CLIP = 1e-3
"""psi is clipped where |C| > 1 - CLIP (psi > 3.8, beyond ~5.4 b from the contour), and the tail moves as the
remainder. Further out the discrete C is no tanh: 1 - |C| is discretization noise and artanh of it is erratic, so
interpolating it there put C errors of ~1e-4 in the far field, and the next steps' error estimate shrank dt 20x
after every remesh (b = 1 um, b/6). The clip's kinks in psi and in the remainder cancel to first order.
Measured at b/6 (ten remeshes of the Case I sphere, b = 0.5 um): F_bm drifts by <= 1.5e-4 at CLIP = 1e-3,
<= 9e-5 at 1e-4 (which costs three more steps after a remesh), 2.3e-2 when C itself is interpolated."""

CORRECTION_ITERATIONS = 8
"""Newton iterations on the two correction scalars (the conditions are at most quadratic: 2-3 suffice)."""


@dataclass(frozen=True)
class NodalP2:
    """The nodes of an order-2 H1 space on a triangle mesh: vertices, then edge midpoints (um)."""

    points: np.ndarray  # (nv + nedge, 2)
    edges: np.ndarray  # (nedge, 2) vertex numbers
    n_vertices: int
    beta: float  # value of an edge bubble at its midpoint

    def dofs(self, values: np.ndarray) -> np.ndarray:
        """Dof vectors (..., nv + nedge) of the P2 fields with nodal ``values`` (..., nv + nedge)."""
        nv = self.n_vertices
        out = np.array(values, dtype=float, copy=True)
        mean = 0.5 * (values[..., self.edges[:, 0]] + values[..., self.edges[:, 1]])
        out[..., nv:] = (values[..., nv:] - mean) / self.beta
        return out

    def values(self, dofs: np.ndarray) -> np.ndarray:
        """Nodal values of P2 dof vectors (the inverse of :meth:`dofs`)."""
        nv = self.n_vertices
        out = np.array(dofs, dtype=float, copy=True)
        out[..., nv:] = 0.5 * (dofs[..., self.edges[:, 0]] + dofs[..., self.edges[:, 1]]) + self.beta * dofs[..., nv:]
        return out


def nodal_p2(space: ng.FESpace) -> NodalP2:
    """:class:`NodalP2` of an order-2 H1 space on a triangle mesh (vertex dofs first, one dof per edge after)."""
    mesh = space.mesh
    if any(el.type != ng.ET.TRIG for el in mesh.Elements(ng.VOL)):
        raise ValueError("nodal P2 transfer needs a triangle mesh")
    nv = mesh.nv
    edges = np.array([(e.vertices[0].nr, e.vertices[1].nr) for e in mesh.edges], dtype=np.int64).reshape(-1, 2)
    if space.ndof != nv + len(edges) or space.GetDofNrs(ng.NodeId(ng.EDGE, 0))[0] != nv:
        raise ValueError("nodal P2 transfer needs H1 order 2 with the edge dofs after the vertex dofs")
    vertices = np.array([v.point for v in mesh.vertices], dtype=float)
    probe = ng.GridFunction(space)
    probe.vec[:] = 0.0
    probe.vec[nv] = 1.0  # the first edge's bubble
    mid = 0.5 * (vertices[edges[0, 0]] + vertices[edges[0, 1]])
    beta = float(probe(mesh(float(mid[0]), float(mid[1]))))
    points = np.concatenate([vertices, 0.5 * (vertices[edges[:, 0]] + vertices[edges[:, 1]])])
    return NodalP2(points, edges, nv, beta)


def profile_argument(C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nodal values of C split into the profile argument psi = artanh C (clipped) and the remainder C - tanh psi."""
    psi = np.arctanh(np.clip(C, -1.0 + CLIP, 1.0 - CLIP))
    return psi, C - np.tanh(psi)


def profile_from_argument(psi: np.ndarray, remainder: np.ndarray) -> np.ndarray:
    """Nodal values of C from its profile argument and remainder (the inverse of :func:`profile_argument`)."""
    return np.tanh(psi) + remainder


def evaluate(fields: list[ng.CoefficientFunction], mesh: ng.Mesh, points: np.ndarray) -> np.ndarray:
    """Values (len(fields), n) of scalar coefficient functions on ``mesh`` at points (n, 2), in one evaluation."""
    located = mesh(points[:, 0].copy(), points[:, 1].copy())
    values = np.asarray(ng.CoefficientFunction(tuple(fields))(located)).reshape(len(points), len(fields))
    return values.T.copy()


def restore_constraints(
    C: np.ndarray,
    nodes: NodalP2,
    grad_C_space: ng.FESpace,
    volume: float,
    area: float,
    b: float,
    integrate_many,
) -> np.ndarray:
    """C dofs with the volume and area functionals (eq 25, 26; without 2 pi) moved back to ``volume``, ``area``.

    Args:
        C: dof vector of C on the new mesh (free and fixed dofs; the corrections vanish on the box).
        nodes: the new space's nodes.
        grad_C_space: the new scalar space.
        volume, area: the values to restore (solver units, over 2 pi).
        b: interface width (solver units).
        integrate_many: the problem's integrator (a list of integrands -> a list of values).
    """
    values = nodes.values(C)
    w1 = nodes.dofs(1.0 - values**2)
    w2 = nodes.dofs(values * (1.0 - values**2))
    gC, g1, g2 = (ng.GridFunction(grad_C_space) for _ in range(3))
    gC.vec.FV().NumPy()[:] = C
    g1.vec.FV().NumPy()[:] = w1
    g2.vec.FV().NumPy()[:] = w2
    k = 3.0 * b / (2.0 * np.sqrt(2.0))  # area density coefficient (forms.area_density)
    r = ng.x
    dC, d1, d2 = ng.grad(gC), ng.grad(g1), ng.grad(g2)
    V0, A0, I1, I2, B1, B2, B11, B12, B22 = integrate_many(
        [
            forms.volume_density(gC) * r,
            forms.area_density(dC, b) * r,
            g1 * r,
            g2 * r,
            k * (dC * d1) * r,
            k * (dC * d2) * r,
            k * (d1 * d1) * r,
            k * (d1 * d2) * r,
            k * (d2 * d2) * r,
        ]
    )
    s = e = 0.0
    for _ in range(CORRECTION_ITERATIONS):
        f_v = V0 - 0.5 * (s * I1 + e * I2) - volume
        f_a = A0 + 2.0 * (s * B1 + e * B2) + s * s * B11 + 2.0 * s * e * B12 + e * e * B22 - area
        jac = np.array([[-0.5 * I1, -0.5 * I2], [2.0 * (B1 + s * B11 + e * B12), 2.0 * (B2 + s * B12 + e * B22)]])
        ds, de = np.linalg.solve(jac, [f_v, f_a])
        s, e = s - ds, e - de
        if abs(ds) + abs(de) < 1e-15:
            break
    return C + s * w1 + e * w2
