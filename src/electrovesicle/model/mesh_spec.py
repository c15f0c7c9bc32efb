"""The ``[mesh]`` section of a configuration: the paper's Q2 rectangles, graded rectangles, or the adaptive interface
mesh; typed, frozen and in SI like :mod:`electrovesicle.model.parameters`, which gathers it into
:class:`~electrovesicle.model.parameters.Config` (and checks it against the other sections there)."""

from __future__ import annotations

from dataclasses import dataclass

from .declare import AUTO, Section, param

__all__ = ["AUTO_H_PER_B", "FAR_FRACTION", "MAX_ELEMENTS_PER_WIDTH", "MESH_KINDS", "MeshSpec"]

MESH_KINDS = ("uniform", "graded", "adaptive")
AUTO_H_PER_B = 6.0
"""Elements per b in the adaptive mesh's band when ``mesh.h_interface = "auto"``: b/6 converges the field energies
and the field-driven shapes to about 1 % (b/4 does not; validation.md#adaptive-interface-mesh, #resolved-field;
docs/decisions.md#meshes)."""
FAR_FRACTION = 30.0
"""The adaptive mesh's far size is min(W, L) / FAR_FRACTION when ``mesh.h_far = 0`` (2 um on the Cell box)."""
MAX_ELEMENTS_PER_WIDTH = 2.0
"""mesh.h / phase_field.b may not exceed this (h = 3 b already fails to relax; validation.md)."""


@dataclass(frozen=True)
class MeshSpec(Section):
    """The mesh of the (r, z) half plane: the paper's Q2 rectangles, graded rectangles, or an adaptive one."""

    SECTION = "mesh"
    kind: str = param(
        "adaptive",
        "-",
        "uniform: Q2 rectangles of edge h over the box (the paper's mesh); graded: edge h on a core around the "
        "vesicle, growing to h_far; adaptive: P2 triangles of h_interface in a band around the C = 0 contour, "
        "growing to h_far, remeshed as the contour moves",
        choices=MESH_KINDS,
    )
    h: float = param(
        7.5e-7, "m", "uniform and graded meshes: element edge (0.75 um gives 40 x 80 on the Cell box)", lo=0
    )
    h_far: float = param(
        0.0,
        "m",
        "graded and adaptive meshes: largest edge far from the vesicle (0: uniform; adaptive: min(W, L) / 30)",
        lo=0,
        lo_open=False,
    )
    core: float = param(
        0.0, "m", "graded mesh: half-size of the square r, abs(z) <= core meshed with edge h", lo=0, lo_open=False
    )
    h_interface: float | str = param(
        AUTO,
        "m",
        f"adaptive mesh: element size in the band around the interface (auto: phase_field.b / {AUTO_H_PER_B:g})",
        lo=0,
        auto=True,
    )
    band: float = param(
        3.0,
        "b",
        "adaptive mesh: half-width of the fine band around the C = 0 contour, in units of phase_field.b",
        lo=1.0,
        lo_open=False,
        hi=20.0,
    )
    remesh_fraction: float = param(
        0.5,
        "-",
        "adaptive mesh: remesh when the C = 0 contour has moved by this fraction of the band's half-width",
        lo=0.0,
        hi=1.0,
    )
    symmetry: str = param(
        "mirror",
        "-",
        "adaptive mesh: mirror: a run symmetric about z = 0 (e11 = 0, no gravity, a centred or symmetric initial "
        "state) is solved on the upper half, the lower half its mirror image; none: on the whole mesh (an up-down "
        "asymmetric instability can then grow)",
        choices=("mirror", "none"),
    )
