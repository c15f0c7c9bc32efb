"""The mirror-symmetric subspace of a run that is symmetric about the electrodes' mid-plane z = 0
(model.md#adaptive-mesh).

With e11 = 0, no gravity and an initial shape centred at z = 0 the model is symmetric under z -> -z: C and P are
even and phi is odd (the electrodes hold phi = +-phi0, so phi = 0 on the mid-plane); in the Stokes model u_r, p and
mu are even and u_z odd. On the mirrored interface mesh every dof of an order-2 H1 space has its mirror image (and
the vertices, the first dofs, the dofs of an order-1 space, among themselves), so an even field is fixed by its
dofs at z >= 0 and an odd one by those at z > 0. Tested with the symmetrized basis functions, the residual of the
whole mesh is the residual integrated over the upper half with the weight 2 r (a basis function off the plane lives
in one half; one on the plane is its own image and gets equal halves). So the forms integrate over the upper half
only, the Newton matrix is factored on the upper half's dofs, and each update is extended to the lower half by its
mirror image: half the assembly and half the factorization, and the state the rest of the code sees is the whole,
exactly symmetric one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import ngsolve as ng
import numpy as np
from scipy.spatial import cKDTree

from ..mesh.interface import UPPER, InterfaceMesh

CF = Any  # an ngsolve CoefficientFunction
Block = tuple[int, int, int]
"""(offset, parity, size) of one stacked field (:class:`MirrorSymmetry`)."""

__all__ = ["Block", "HalfPlane", "MirrorSymmetry", "MirroredInverse", "SYMMETRY_TOL", "mirror_images"]

SYMMETRY_TOL = 1e-8
"""A state whose C differs from its mirror image by more than this (max over the dofs) is solved on the whole mesh."""
MATCH_TOL = 1e-9
"""Distance (relative to the box) within which a node's mirror image must lie on a mirrored mesh."""


def mirror_images(points: np.ndarray) -> np.ndarray | None:
    """Index of each node's mirror image (r, -z) among ``points`` (n, 2); None if some node has none."""
    pts = np.asarray(points, dtype=float)
    scale = max(float(np.max(np.abs(pts))), 1.0)
    distance, image = cKDTree(pts).query(pts * np.array([1.0, -1.0]))
    if np.max(distance) > MATCH_TOL * scale:
        return None
    return np.asarray(image, dtype=np.int64)


@dataclass(frozen=True)
class MirrorSymmetry:
    """Which dofs of a vector of stacked order-2 (and order-1) fields mirror which, and with what sign.

    Attributes:
        image: mirror image of each scalar dof (a permutation and its own inverse).
        lower: scalar dofs strictly below the mid-plane.
        on_plane: scalar dofs on the mid-plane.
        blocks: (offset, parity, size) of each stacked field: +1 even (C, P, u_r, p), -1 odd (phi, u_z); size its
            dofs: the order-2 spaces' ``len(image)``, an order-1 space's (the pressure) the vertices, which come
            first in the order-2 numbering and are mirrored among themselves.
    """

    image: np.ndarray
    lower: np.ndarray
    on_plane: np.ndarray
    blocks: tuple[Block, ...]

    @classmethod
    def of_nodes(cls, points: np.ndarray, blocks: tuple[Block, ...]) -> MirrorSymmetry | None:
        """The symmetry of the scalar space whose dofs sit at ``points`` (um); None if the mesh is not mirrored."""
        image = mirror_images(points)
        if image is None:
            return None
        z = np.asarray(points, dtype=float)[:, 1]
        on_plane = image == np.arange(len(image))
        return cls(image, np.nonzero((z < 0.0) & ~on_plane)[0], np.nonzero(on_plane)[0], blocks)

    def with_blocks(self, blocks: tuple[Block, ...]) -> MirrorSymmetry:
        """The same scalar map for another stacking of the fields (e.g. the Newton matrix's reduced space)."""
        return MirrorSymmetry(self.image, self.lower, self.on_plane, blocks)

    def _dofs(self, size: int) -> tuple[np.ndarray, np.ndarray]:
        """The lower half's and the plane's dofs of a field with ``size`` dofs (the first ``size`` scalar dofs)."""
        if size == len(self.image):
            return self.lower, self.on_plane
        if np.any(self.image[:size] >= size):
            raise ValueError(f"a field of {size} dofs is not closed under the mirror map")
        return self.lower[self.lower < size], self.on_plane[self.on_plane < size]

    def free(self, freedofs: ng.BitArray) -> ng.BitArray:
        """``freedofs`` without the lower half's dofs, and without the odd fields' dofs on the plane (phi = 0)."""
        free = np.array(freedofs, dtype=bool)
        for offset, parity, size in self.blocks:
            lower, on_plane = self._dofs(size)
            free[offset + lower] = False
            if parity < 0:
                free[offset + on_plane] = False
        return ng.BitArray(free.tolist())

    def extend(self, u: np.ndarray) -> np.ndarray:
        """u with its lower half (and the odd fields' plane) set from the upper half's mirror image, in place."""
        for offset, parity, size in self.blocks:
            lower, on_plane = self._dofs(size)
            u[offset + lower] = parity * u[offset + self.image[lower]]
            if parity < 0:
                u[offset + on_plane] = 0.0
        return u

    def asymmetry(self, u: np.ndarray, offset: int = 0) -> float:
        """max |f - f o mirror| of the even field at ``offset`` (C by default)."""
        n = len(self.image)
        field = u[offset : offset + n]
        return float(np.max(np.abs(field - field[self.image]))) if n else 0.0


class MirroredInverse(ng.BaseMatrix):
    """An inverse on the upper half's dofs, its result extended to the lower half (:meth:`MirrorSymmetry.extend`).

    Args:
        inner: the inverse (an NGSolve operator on vectors of the stacked fields).
        symmetry: the fields' mirror map in that stacking.
    """

    def __init__(self, inner: Any, symmetry: MirrorSymmetry) -> None:
        super().__init__()
        self.inner, self.symmetry = inner, symmetry

    def Height(self) -> int:  # noqa: N802 (NGSolve's interface)
        return int(self.inner.height)

    def Width(self) -> int:  # noqa: N802
        return int(self.inner.width)

    def Mult(self, x: ng.BaseVector, y: ng.BaseVector) -> None:  # noqa: N802
        y.data = self.inner * x
        self.symmetry.extend(y.FV().NumPy())


class HalfPlane:
    """The forms' domain: the (r, z) half plane, or its upper half under a mirror map, with weight and measures.

    The mirror symmetry is a property of the layout (which dofs mirror which, :class:`MirrorSymmetry`) and of the
    measure (the forms integrate over the upper half with the weight 2 r). :attr:`mirror` is set when the problem is
    built (:meth:`eligible`) and dropped by :meth:`match_symmetry` for a state that is not symmetric.

    Args:
        mesh: the problem's mesh.
        mirror: the dofs' mirror map, or None to solve on the whole mesh.
    """

    def __init__(self, mesh: ng.Mesh, mirror: MirrorSymmetry | None) -> None:
        self.mesh, self.mirror = mesh, mirror
        self.r = ng.x

    @staticmethod
    def eligible(layout: Any, symmetry: str, e11: float, z0: float) -> bool:
        """Whether a run may be solved on the upper half: a mirrored interface mesh, ``mesh.symmetry = "mirror"``,
        e11 = 0 (it breaks the symmetry in both field models) and a shape centred at z = 0 (the problem also needs
        no gravity)."""
        mirrored = isinstance(layout, InterfaceMesh) and layout.mirrored
        return mirrored and symmetry == "mirror" and e11 == 0.0 and z0 == 0.0

    def match_symmetry(self, u: np.ndarray) -> None:
        """Solve on the whole mesh from now on if the state u is not mirror-symmetric (e.g. an earlier run's).

        Call before the forms are built: they integrate over the upper half only while :attr:`mirror` is set.
        """
        if self.mirror is not None and self.mirror.asymmetry(u) > SYMMETRY_TOL:
            self.drop_symmetry()

    def drop_symmetry(self) -> None:
        """Solve on the whole mesh (no mirror map)."""
        self.mirror = None

    def symmetrized(self, u: np.ndarray) -> np.ndarray:
        """u with its lower half the mirror image of its upper half (u itself without a mirror map)."""
        return u if self.mirror is None else self.mirror.extend(np.array(u, copy=True))

    @property
    def weight(self) -> CF:
        """The forms' weight: r, or 2 r over the upper half (module docstring)."""
        return self.r if self.mirror is None else 2.0 * self.r

    def measure(self, measure: Any) -> ng.comp.DifferentialSymbol:
        """``measure`` (a fem/mesh/quadrature.py function) for the forms: the whole mesh, or its upper half."""
        return measure() if self.mirror is None else measure(self.mesh.Materials(UPPER))

    def free_dofs(self, space: ng.FESpace, blocks: tuple[Block, ...] | None = None) -> ng.BitArray:
        """``space``'s free dofs for Newton: without the lower half's under a mirror map (``blocks`` its fields)."""
        if self.mirror is None:
            return space.FreeDofs()
        return self.mirror.with_blocks(blocks or self.mirror.blocks).free(space.FreeDofs())

    def integrate(self, integrands: list[ng.CoefficientFunction], order: int, upper_half: bool) -> list[float]:
        """Integrals of ``integrands`` over the mesh, or its upper half, with the Gauss rule of ``order``, in one
        pass (shared subexpressions once; ``Integrate`` takes no measure for a vector integrand)."""
        region = self.mesh.Materials(UPPER) if upper_half else None
        values = ng.Integrate(ng.CoefficientFunction(tuple(integrands)), self.mesh, order=order, definedon=region)
        return [float(v) for v in values]

    def integrate_even(self, integrands: list[ng.CoefficientFunction], order: int, even: bool) -> list[float]:
        """:meth:`integrate` over the whole mesh; ``even``: the integrands are even in z at the held state, and
        under a mirror map (a symmetric state) they are then twice their upper half's integral. With
        ``order=ENERGY_ORDER`` the values agree bitwise with one ``Integrate`` of each with the energy rule."""
        upper_half = even and self.mirror is not None
        values = self.integrate(integrands, order, upper_half)
        return [2.0 * v for v in values] if upper_half else values

    def mirrored_inverse(self, inverse: Any) -> Any:
        """A Newton matrix's inverse on full vectors, its updates extended to the lower half under a mirror map."""
        return inverse if self.mirror is None else MirroredInverse(inverse, self.mirror)
