"""Stops for vesicles that travel: a steady shape migrating at constant speed, and contact with the box.

With e11 != 0 the flow is not the gradient of one functional (phi solves the conduction equation, not the
minimum of the dielectric energy; docs/model.md §7, §10), and the vesicle can settle into a travelling state
C(r, z, t) = C*(r, z - v t): the shape is steady while the centroid moves at a constant speed v. The
descriptors then oscillate with the period of crossing one element (the mesh pins the diffuse layer), so the
F_bm-rate test of :class:`~electrovesicle.observers.SteadyStateStop` never passes and the run would go to t_end.

:class:`SteadyMigrationStop` compares time averages over two consecutive windows, each spanning a centroid
displacement of ``window`` (one element edge: one period of the pinning oscillation). Both stops read only the
history and the current snapshot, so a resumed run decides exactly as an uninterrupted one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .observables import Snapshot

__all__ = ["BoxContactStop", "MigrationWindows", "SteadyMigrationStop", "migration_windows"]

ENERGY_KEYS = ("bending_energy_J", "flexoelectric_energy_J", "membrane_dielectric_energy_J")
"""Energies compared relative to the window mean of |F_bm|."""
SHAPE_KEYS = ("aspect_ratio", "up_down_asymmetry")
"""Dimensionless descriptors compared as absolute differences."""


@dataclass(frozen=True)
class MigrationWindows:
    """Two consecutive windows of equal centroid displacement ending at the last history row.

    Attributes:
        change: largest relative change between the windows' time averages (energies over |F_bm|,
            descriptors absolute, speed over the later window's speed).
        velocity: mean centroid velocity of the later window, m/s.
        start_time: time where the earlier window starts, s.
    """

    change: float
    velocity: float
    start_time: float


def _mean(values: np.ndarray, t: np.ndarray) -> float:
    return float(np.trapezoid(values, t) / (t[-1] - t[0]))


def _window_start(z: np.ndarray, end: int, window: float) -> int | None:
    far = np.nonzero(np.abs(z[end] - z[: end + 1]) >= window)[0]
    return int(far[-1]) if len(far) else None


def migration_windows(history: list[dict[str, float]], window: float) -> MigrationWindows | None:
    """Compare the last two windows of ``window`` (m) centroid displacement each; None if it has not moved 2 windows.

    Args:
        history: history rows (SI), oldest first.
        window: centroid displacement spanned by each window, m.
    """
    if len(history) < 3:
        return None
    t = np.array([row["time_s"] for row in history])
    z = np.array([row["centroid_z_m"] for row in history])
    end = len(t) - 1
    middle = _window_start(z, end, window)
    first = None if middle is None else _window_start(z, middle, window)
    if middle is None or first is None or middle == end or first == middle:
        return None
    earlier, later = slice(first, middle + 1), slice(middle, end + 1)
    v_earlier = (z[middle] - z[first]) / (t[middle] - t[first])
    v_later = (z[end] - z[middle]) / (t[end] - t[middle])
    if v_earlier * v_later <= 0.0:
        return None
    changes = [abs(v_later - v_earlier) / abs(v_later)]
    scale = abs(_mean(np.array([row["bending_energy_J"] for row in history])[later], t[later]))
    for key in ENERGY_KEYS + SHAPE_KEYS:
        q = np.array([row[key] for row in history])
        difference = abs(_mean(q[later], t[later]) - _mean(q[earlier], t[earlier]))
        changes.append(difference / scale if key in ENERGY_KEYS else difference)
    if not np.all(np.isfinite(changes)):
        return None
    return MigrationWindows(float(max(changes)), float(v_later), float(t[first]))


class SteadyMigrationStop:
    """Stop a travelling vesicle whose shape and speed no longer change between displacement windows.

    The reason reads ``steady migration at V um/ks`` (V signed, up is positive).

    Args:
        window: centroid displacement of each window, m (``mesh.h``: one pinning period).
        tol: largest allowed change between the windows (``time.migration_tol``).
        patience: consecutive accepted steps that must satisfy it.
    """

    def __init__(self, window: float, tol: float, patience: int = 3) -> None:
        self.window = window
        self.tol = tol
        self.patience = patience

    def initialize(self, context: Any) -> None:
        pass

    def handle(self, context: Any, snapshot: Snapshot) -> str | None:
        history = context.history
        if len(history) < self.patience + 3:
            return None
        last = None
        for back in range(self.patience):
            last = migration_windows(history[: len(history) - back], self.window)
            if last is None or last.change >= self.tol:
                return None
        assert last is not None
        velocity = migration_windows(history, self.window)
        assert velocity is not None
        return f"steady migration at {velocity.velocity * 1e9:.3g} um/ks"

    def finalize(self, context: Any, result: Any) -> None:
        pass


class BoxContactStop:
    """Stop when the C = 0 contour comes within ``gap`` of an electrode or of the side wall.

    Past that point the diffuse layer meets the box boundary and the run no longer describes a free vesicle.

    Args:
        half_width: box half-width W/2, m.
        half_height: box half-height L/2, m.
        gap: smallest allowed distance, m (4 b: where the tanh profile has reached |C| = 0.99).
    """

    def __init__(self, half_width: float, half_height: float, gap: float) -> None:
        self.half_width = half_width
        self.half_height = half_height
        self.gap = gap

    def initialize(self, context: Any) -> None:
        pass

    def handle(self, context: Any, snapshot: Snapshot) -> str | None:
        contour = snapshot.contour
        if not len(contour):
            return None
        walls = (
            ("top electrode", self.half_height - float(np.max(contour[:, 1]))),
            ("bottom electrode", float(np.min(contour[:, 1])) + self.half_height),
            ("side wall", self.half_width - float(np.max(contour[:, 0]))),
        )
        for name, distance in walls:
            if distance < self.gap:
                return f"stopped: the membrane is {distance * 1e6:.2f} um from the {name}"
        return None

    def finalize(self, context: Any, result: Any) -> None:
        pass
