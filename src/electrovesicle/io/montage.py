"""Montage of the final C and phi maps of several run folders (ramp levels, sweep points)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import h5py
import matplotlib.pyplot as plt
import numpy as np

from .plotting import UM, plot_phase_field

__all__ = ["save_montage", "plot_potential"]


def plot_potential(grid_r: np.ndarray, grid_z: np.ndarray, phi: np.ndarray, contour: np.ndarray, ax=None):
    """phi (V) on the meridian plane, mirrored about the axis, with the C = 0 contour."""
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 6))
    r = np.concatenate([-grid_r[:0:-1], grid_r]) * UM
    field = np.concatenate([phi[:, :0:-1], phi], axis=1)
    mesh = ax.pcolormesh(r, grid_z * UM, field, cmap="viridis", shading="auto", rasterized=True)
    if len(contour):
        ax.plot(contour[:, 0] * UM, contour[:, 1] * UM, "w-", lw=0.8)
        ax.plot(-contour[:, 0] * UM, contour[:, 1] * UM, "w-", lw=0.8)
    ax.set_aspect("equal")
    ax.figure.colorbar(mesh, ax=ax, shrink=0.6, label="phi (V)")
    return ax


def save_montage(folders: Sequence[Path], labels: Sequence[str], path: Path) -> None:
    """Two rows (C, phi) by one column per folder, each titled with its label (e.g. "E0 = 10 kV/m")."""
    path.parent.mkdir(parents=True, exist_ok=True)
    n = max(len(folders), 1)
    fig, axes = plt.subplots(2, n, figsize=(2.6 * n, 7), squeeze=False, layout="constrained")
    for j, (folder, label) in enumerate(zip(folders, labels, strict=True)):
        grid = Path(folder) / "fields" / "final_grid.h5"
        if not grid.is_file():
            axes[0, j].set_title(f"{label}: no final state")
            continue
        with h5py.File(grid, "r") as f:
            r, z, C, phi, contour = (np.array(f[k]) for k in ("grid_r", "grid_z", "C", "phi", "contour"))
        plot_phase_field(r, z, C, contour, ax=axes[0, j], title=label)
        plot_potential(r, z, phi, contour, ax=axes[1, j])
    fig.savefig(path, dpi=90)
    plt.close(fig)
