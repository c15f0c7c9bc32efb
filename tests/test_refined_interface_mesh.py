"""The interface mesh made by netgen at twice the sizes and refined once, and the files of runs on netgen's own
mesh (refinements 0, written before 0.17), which are read on the mesh they were written on."""

from __future__ import annotations

import dataclasses

import h5py
import numpy as np
import pytest
from scipy.spatial import cKDTree
from test_adaptive_mesh import ADAPTIVE, _Interrupt

from electrovesicle import run
from electrovesicle.fem.interface_mesh import REFINEMENTS, InterfaceMesh, resample_polyline
from electrovesicle.fem.problem import PhaseFieldProblem, default_layout
from electrovesicle.fem.remesh import transfer_vectors
from electrovesicle.io.checkpoint import CHECKPOINT_FILE, Checkpointer, load_checkpoint, save_checkpoint
from electrovesicle.io.state_io import STATE_FILE, save_state
from electrovesicle.model.config_io import apply_overrides, load_preset
from electrovesicle.model.scaling import Dimensionless
from electrovesicle.simulation.driver import simulate
from electrovesicle.stepping.stepper import SolverState

SHORT = [*ADAPTIVE, "initial.shape=prolate", "time.t_end=2"]


def _config(extra: tuple[str, ...] = ()):
    return apply_overrides(load_preset("cell-case1"), [*SHORT, *extra])


def _on_netgens_own_mesh(problem: PhaseFieldProblem) -> PhaseFieldProblem:
    layout = problem.layout
    assert isinstance(layout, InterfaceMesh) and layout.refinements == REFINEMENTS == 1
    return PhaseFieldProblem(problem.config, dataclasses.replace(layout, refinements=0))


def _band_edges(problem: PhaseFieldProblem) -> np.ndarray:
    """Lengths of the edges whose midpoints lie within the band of the mesh's contour."""
    layout = problem.layout
    vertices = np.array([v.point for v in problem.mesh.vertices])
    edges = problem.p2_nodes.edges
    mid = 0.5 * (vertices[edges[:, 0]] + vertices[edges[:, 1]])
    distance, _ = cKDTree(resample_polyline(layout.contour, 0.1 * layout.h_interface)).query(mid)
    inside = distance < layout.band - 2 * layout.h_interface
    return np.linalg.norm(vertices[edges[inside, 0]] - vertices[edges[inside, 1]], axis=1)


def test_the_refined_mesh_has_the_sizes_of_netgens_own():
    """The band's edge lengths and about the element count of netgen meshing h_interface directly (measured: 2 % more
    elements at b/6 on the Case I sphere, docs/decisions.md; here 12 %), on another vertex set. netgen's edges are
    about 1.2 h_interface in the band either way (median; measured 1.24 and 1.26)."""
    refined = PhaseFieldProblem(_config())
    direct = _on_netgens_own_mesh(refined)
    ours, netgens = _band_edges(refined), _band_edges(direct)
    for q in (5, 50, 95):
        assert np.percentile(ours, q) == pytest.approx(np.percentile(netgens, q), rel=0.05)
    assert refined.mesh.ne == pytest.approx(direct.mesh.ne, rel=0.15)
    assert refined.space.ndof != direct.space.ndof


def test_a_state_file_on_netgens_own_mesh_is_interpolated_from_that_mesh(tmp_path):
    """A state file without ``mesh_refinements`` lives on netgen's own mesh: rebuilt as such and interpolated (a
    copy would put C on the wrong nodes, an interpolation from the refined mesh would read a vector of the wrong
    length)."""
    first = run(_config(), out=tmp_path / "first")
    old = _on_netgens_own_mesh(first.problem)
    (u_old,) = transfer_vectors(first.problem, old, [first.state.u])
    path = tmp_path / "first" / STATE_FILE
    save_state(path, old, first.summary["time"], u_old)
    with h5py.File(path, "a") as f:
        del f.attrs["mesh_refinements"]  # as written before 0.17
    again = run(_config(("initial.shape=from", f"initial.from={tmp_path}/first", "time.t_end=1e-3")))
    assert again.summary["elements"] == first.summary["elements"]  # today's mesh around the same contour
    before, after = first.history[-1], again.history[0]
    assert after["contour_volume_ratio"] == pytest.approx(before["contour_volume_ratio"], abs=2e-3)
    assert after["aspect_ratio"] == pytest.approx(before["aspect_ratio"], abs=2e-3)


def test_a_checkpoint_on_netgens_own_mesh_resumes_on_it(tmp_path):
    """A format-2 checkpoint (no ``mesh_refinements``) is read as netgen's own mesh and the run continues there."""
    config = _config(("output.checkpoint_every=1",))
    simulate(config, [Checkpointer(tmp_path, 1), _Interrupt(3)])
    checkpoint = load_checkpoint(tmp_path / CHECKPOINT_FILE)
    assert checkpoint.mesh_refinements == REFINEMENTS
    nd = Dimensionless.from_config(config)
    refined = PhaseFieldProblem(config, default_layout(config, nd, checkpoint.mesh_contour))
    problem = PhaseFieldProblem(config, default_layout(config, nd, checkpoint.mesh_contour, refinements=0))
    state = checkpoint.state
    moved = transfer_vectors(refined, problem, [state.u, *(u for _, u in state.previous)])
    previous = tuple((t, u) for (t, _), u in zip(state.previous, moved[1:], strict=True))
    old = dataclasses.replace(checkpoint, state=SolverState(state.t, moved[0], previous), mesh_refinements=0)
    save_checkpoint(tmp_path / CHECKPOINT_FILE, old)
    with h5py.File(tmp_path / CHECKPOINT_FILE, "a") as f:
        del f.attrs["mesh_refinements"]
        f.attrs["format"] = 2
    resumed = simulate(config, [Checkpointer(tmp_path, 1)], resume=load_checkpoint(tmp_path / CHECKPOINT_FILE))
    assert resumed.status == "reached t_end" and resumed.stats.remeshes == 0
    assert resumed.summary["elements"] == problem.mesh.ne != refined.mesh.ne
