"""Figures of a run. Every function takes ``ax=None`` (or ``axes``) and returns what it drew on."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402

from ..observe.observables import EV  # noqa: E402

__all__ = ["plot_contours", "plot_histories", "plot_interface_width", "plot_phase_field", "save_animation"]

UM = 1e6
CMAP = "RdBu_r"  # the paper's convention: C = +1 red (outside), C = -1 blue (inside)


def plot_phase_field(
    grid_r: np.ndarray,
    grid_z: np.ndarray,
    C: np.ndarray,
    contour: np.ndarray | None = None,
    ax: Any = None,
    title: str = "",
) -> Any:
    """C on the meridian plane, mirrored about the axis, with the C = 0 contour (black)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 6))
    r = np.concatenate([-grid_r[:0:-1], grid_r]) * UM
    field = np.concatenate([C[:, :0:-1], C], axis=1)
    ax.pcolormesh(r, grid_z * UM, field, cmap=CMAP, vmin=-1, vmax=1, shading="auto", rasterized=True)
    if contour is not None and len(contour):
        ax.plot(contour[:, 0] * UM, contour[:, 1] * UM, "k-", lw=1)
        ax.plot(-contour[:, 0] * UM, contour[:, 1] * UM, "k-", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("r (um)")
    ax.set_ylabel("z (um)")
    if title:
        ax.set_title(title)
    return ax


def plot_contours(contours: Sequence[tuple[float, np.ndarray]], ax: Any = None) -> Any:
    """C = 0 contours (r, z in m) at several times (s), coloured from early to late."""
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 5))
    cmap = plt.get_cmap("viridis")
    n = max(len(contours) - 1, 1)
    for i, (t, pts) in enumerate(contours):
        if len(pts):
            ax.plot(pts[:, 0] * UM, pts[:, 1] * UM, color=cmap(i / n), lw=1, label=f"t = {t:.3g} s")
    ax.set_aspect("equal")
    ax.set_xlabel("r (um)")
    ax.set_ylabel("z (um)")
    if len(contours) <= 8:
        ax.legend(fontsize=7)
    return ax


def plot_interface_width(contour: np.ndarray, widths: np.ndarray, b: float, ax: Any = None) -> Any:
    """Local interface width along the C = 0 contour (top pole at s = 0) against the nominal b (m)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3))
    if len(contour) > 1 and len(widths) == len(contour):
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(contour, axis=0).T))])
        ax.plot(s * UM, widths * UM, "-", label="1/(sqrt2 |grad C|)")
    ax.axhline(b * UM, color="k", ls="--", lw=0.8, label="b")
    ax.set_xlabel("arc length from the top pole (um)")
    ax.set_ylabel("interface width (um)")
    ax.legend(fontsize=7)
    return ax


HISTORY_PANELS = (
    ("bending_energy_J", 1 / EV, "F_bm (eV)"),
    ("area_functional_m2", 1e12, "A, eq 26 (um^2)"),
    ("volume_functional_m3", 1e18, "V, eq 25 (um^3)"),
    ("osmotic_pressure_Pa", 1.0, "dp (Pa)"),
    ("surface_tension_N_per_m", 1e6, "gamma (uN/m)"),
)


def plot_histories(history: Sequence[dict[str, float]], axes: Any = None) -> Any:
    """The histories of the paper's Fig 3 (b)-(f): F_bm, A, V, dp, gamma against time."""
    if axes is None:
        _, axes = plt.subplots(1, len(HISTORY_PANELS), figsize=(3.2 * len(HISTORY_PANELS), 3), layout="constrained")
    t = np.array([row["time_s"] for row in history])
    for ax, (key, scale, label) in zip(axes, HISTORY_PANELS, strict=True):
        ax.plot(t, np.array([row[key] for row in history]) * scale, "-")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(label)
        ax.ticklabel_format(useOffset=False, axis="y")
    return axes


def save_animation(frames: Sequence[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]], path: Path) -> None:
    """An animated GIF of C maps with their contours; frames are (t, grid_r, grid_z, C, contour)."""
    fig, ax = plt.subplots(figsize=(3.5, 5))

    def draw(i: int) -> list[Any]:
        ax.clear()
        t, r, z, C, contour = frames[i]
        plot_phase_field(r, z, C, contour, ax=ax, title=f"t = {t:.4g} s")
        return []

    anim = animation.FuncAnimation(fig, draw, frames=len(frames), blit=False)
    anim.save(str(path), writer=animation.PillowWriter(fps=4), dpi=60)
    plt.close(fig)
