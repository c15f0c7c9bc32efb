"""Saving and loading solver states (HDF5), for ``initial.shape = "from"`` and for ParaView-free reuse."""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from .parameters import ConfigError
from .problem import PhaseFieldProblem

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
        f.attrs["h_far_um"] = problem.box.h_far
        f.attrs["core_um"] = problem.box.core
        f.attrs["n_scalar"] = problem.n_scalar
        f.attrs["layout"] = "C, P (Q2 H1 dofs, solver units), osmotic pressure, surface tension"
        f.flush()
        os.fsync(f.id.get_vfd_handle())
    os.replace(tmp, path)


def load_state_C(run_dir: str, problem: PhaseFieldProblem) -> np.ndarray:
    """The C dofs of the final state of an earlier run on the same mesh."""
    path = Path(run_dir) / STATE_FILE
    if not path.is_file():
        raise ConfigError(f"initial.from = {run_dir!r}: no {STATE_FILE} there (not a finished run folder)")
    with h5py.File(path, "r") as f:
        same = (
            int(f.attrs["nr"]) == problem.box.nr
            and int(f.attrs["nz"]) == problem.box.nz
            and abs(float(f.attrs["half_width_um"]) - problem.box.half_width) < 1e-9
            and abs(float(f.attrs["half_height_um"]) - problem.box.half_height) < 1e-9
            and abs(float(f.attrs.get("h_far_um", 0.0)) - problem.box.h_far) < 1e-9
            and abs(float(f.attrs.get("core_um", 0.0)) - problem.box.core) < 1e-9
        )
        if not same:
            raise ConfigError(
                f"initial.from = {run_dir!r}: that run used another mesh or box; "
                "allowed: the same W, L, mesh.h, mesh.h_far and mesh.core"
            )
        u = np.array(f["u"])
    return u[: problem.n_scalar].copy()
