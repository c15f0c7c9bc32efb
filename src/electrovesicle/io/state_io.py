"""Saving and loading solver states (HDF5), for ``initial.shape = "from"`` and for ParaView-free reuse."""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from ..fem.problem import PhaseFieldProblem
from ..model.parameters import ConfigError

__all__ = ["STATE_FILE", "load_state_C", "save_state"]

STATE_FILE = "fields/state.h5"


def save_state(path: Path, problem: PhaseFieldProblem, t_seconds: float, u: np.ndarray) -> None:
    """Write the solution vector and the mesh it lives on, atomically (temp file + rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".h5.tmp")
    with h5py.File(tmp, "w") as f:
        f["u"] = u
        f.attrs["time_s"] = t_seconds
        f.attrs["nr"] = problem.box.nr
        f.attrs["nz"] = problem.box.nz
        f.attrs["half_width_um"] = problem.box.half_width
        f.attrs["half_height_um"] = problem.box.half_height
        f["r_nodes_um"] = problem.box.r_nodes
        f["z_nodes_um"] = problem.box.z_nodes
        f.attrs["n_scalar"] = problem.n_scalar
        f.attrs["layout"] = "C, P (Q2 H1 dofs, solver units), osmotic pressure, surface tension"
        f.flush()
        os.fsync(f.id.get_vfd_handle())
    os.replace(tmp, path)


def _same_nodes(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=0.0, atol=1e-9))


def load_state_C(run_dir: str, problem: PhaseFieldProblem) -> np.ndarray:
    """The C dofs of the final state of an earlier run on the same mesh."""
    path = Path(run_dir) / STATE_FILE
    if not path.is_file():
        raise ConfigError(f"initial.from = {run_dir!r}: no {STATE_FILE} there (not a finished run folder)")
    with h5py.File(path, "r") as f:
        box = problem.box
        same = (
            int(f.attrs["nr"]) == box.nr
            and int(f.attrs["nz"]) == box.nz
            and abs(float(f.attrs["half_width_um"]) - box.half_width) < 1e-9
            and abs(float(f.attrs["half_height_um"]) - box.half_height) < 1e-9
        )
        if same and "r_nodes_um" in f:  # since 0.5: the node coordinates themselves
            same = _same_nodes(np.array(f["r_nodes_um"]), box.r_nodes) and _same_nodes(
                np.array(f["z_nodes_um"]), box.z_nodes
            )
        elif same:  # written before 0.5, always on a uniform mesh
            same = not box.graded
        if not same:
            raise ConfigError(
                f"initial.from = {run_dir!r}: that run used another mesh or box; "
                "allowed: the same W, L and mesh nodes (mesh.h, mesh.h_far, mesh.core)"
            )
        u = np.array(f["u"])
    return u[: problem.n_scalar].copy()
