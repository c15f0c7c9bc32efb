"""The structured (r, z) mesh, uniform and graded (issue "Speed": coarser elements away from the interface)."""

from __future__ import annotations

import ngsolve as ng
import numpy as np
import pytest
from conftest import FIELD_OBSERVABLES

from electrovesicle import load_preset, run
from electrovesicle.config_io import apply_overrides
from electrovesicle.mesh import GROWTH, BoxMesh, graded_nodes
from electrovesicle.potential import Conductivities, PotentialSolver


def test_uniform_nodes_are_the_paper_mesh():
    box = BoxMesh(30.0, 30.0, 0.75)
    assert (box.nr, box.nz, box.graded) == (40, 80, False)
    assert np.allclose(np.diff(box.z_nodes), 0.75) and box.fine_edge_z == pytest.approx(0.75)
    assert np.array_equal(graded_nodes(30.0, 0.75, 14.0, 0.0), np.linspace(0.0, 30.0, 41))  # h_far = 0: uniform


@pytest.mark.parametrize(
    ("length", "h", "core", "h_far"), [(30.0, 0.75, 14.0, 3.0), (30.0, 0.5, 13.0, 1.5), (78.0, 1.95, 30.0, 10.0)]
)
def test_graded_nodes_keep_h_on_the_core_and_grow_gently(length, h, core, h_far):
    nodes = graded_nodes(length, h, core, h_far)
    edges = np.diff(nodes)
    n_core = round(core / h)
    assert nodes[0] == 0.0 and nodes[-1] == pytest.approx(length, rel=1e-12)
    assert np.allclose(edges[:n_core], h, rtol=1e-12)
    assert np.all(edges > 0) and np.all(edges[1:] / edges[:-1] <= GROWTH * 1.5)  # 1.5: the final stretch
    assert edges.max() <= 1.5 * h_far and len(edges) < length / h


def test_graded_box_is_symmetric_with_fewer_elements():
    uniform, graded = BoxMesh(30.0, 30.0, 0.75), BoxMesh(30.0, 30.0, 0.75, 3.0, 14.0)
    z = graded.z_nodes
    assert graded.graded and np.allclose(z, -z[::-1]) and 0.0 in z
    assert graded.fine_edge_z == pytest.approx(0.75)
    assert graded.nr * graded.nz < 0.5 * uniform.nr * uniform.nz
    assert np.array_equal(graded.sample_axes(4)[0], uniform.sample_axes(4)[0])  # observation grid follows h


def test_linear_potential_is_exact_on_a_graded_mesh():
    """C = 1 everywhere: phi = -E0 z is in the Q2 space of any rectangle mesh, graded or not."""
    mesh = BoxMesh(30.0, 30.0, 2.0, 6.0, 12.0).build()
    e0 = 0.01
    phi = PotentialSolver(mesh, 30.0, Conductivities(0.3, 3e-7, 1.2)).solve(ng.CoefficientFunction(1.0), e0)
    assert ng.Integrate((phi + e0 * ng.y) ** 2 * ng.x, mesh) ** 0.5 < 1e-12


def test_graded_mesh_gives_the_uniform_mesh_equilibrium():
    """Case II at 30 kV/m on the coarse mesh (h = 2 um, b = 1 um), uniform vs graded beyond 14 um to 6 um edges.

    Measured: energies, aspect and transmembrane voltage agree to 1-2e-4, the multipliers to 5e-3 (dp) and
    9e-3 (gamma), which respond to the small volume difference (validation.md, graded mesh)."""
    base = ["mesh.h=2e-6", "phase_field.b=1e-6", "time.dt0=1.0", "time.dt_min=1e-3", "field.E0=3e4"]
    uniform = run(apply_overrides(load_preset("cell-case2"), base)).summary
    graded = run(apply_overrides(load_preset("cell-case2"), [*base, "mesh.h_far=6e-6", "mesh.core=14e-6"])).summary
    assert graded["status"] == uniform["status"] == "equilibrium"
    assert graded["shape_class"] == uniform["shape_class"]
    for key in (*FIELD_OBSERVABLES, "transmembrane_voltage_top_V"):
        assert graded[key] == pytest.approx(uniform[key], rel=1e-3), key
