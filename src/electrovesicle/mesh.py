"""Structured mesh of quadrilaterals on the axisymmetric (r, z) half plane (paper §5.1)."""

from __future__ import annotations

from dataclasses import dataclass

from ngsolve import Mesh
from ngsolve.meshes import MakeStructured2DMesh

__all__ = ["BoxMesh", "AXIS", "ELECTRODES_AND_WALL", "element_edge_z"]

AXIS = "left"
"""Boundary r = 0: natural (symmetry) condition for every field."""
ELECTRODES_AND_WALL = "bottom|right|top"
"""Boundaries z = -L/2, r = W/2, z = +L/2: C = 1, P = 0 (paper §5.1)."""


@dataclass(frozen=True)
class BoxMesh:
    """Rectangles of size about h on r in [0, half_width], z in [-half_height, half_height].

    All lengths in solver units (um).
    """

    half_width: float
    half_height: float
    h: float

    @property
    def nr(self) -> int:
        return max(1, round(self.half_width / self.h))

    @property
    def nz(self) -> int:
        return max(1, round(2.0 * self.half_height / self.h))

    def build(self) -> Mesh:
        """The NGSolve mesh; x is r, y is z; boundaries bottom, right, top, left (= axis)."""
        w, hh = self.half_width, self.half_height
        return MakeStructured2DMesh(
            quads=True,
            nx=self.nr,
            ny=self.nz,
            mapping=lambda x, y: (w * x, -hh + 2.0 * hh * y),
        )


def element_edge_z(W: float, L: float, h: float) -> float:
    """Axial edge of the elements BoxMesh builds for box width W, height L and target edge h (any unit)."""
    return L / BoxMesh(W / 2, L / 2, h).nz
