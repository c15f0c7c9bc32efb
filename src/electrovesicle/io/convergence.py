"""The tables and the figure of a sharp-interface study: ``convergence.csv``, ``convergence.md``, ``convergence.png``.

A :class:`ConvergenceTable` holds one row per summary key: its value at each interface width b (largest
first; None where the width's run failed), the b -> 0 extrapolated value, the order and a note. The numbers are
computed by :mod:`electrovesicle.studies.converge`; this module only writes and draws them.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FixedLocator, FormatStrFormatter, NullFormatter

from .output import atomic_write_text
from .plotting import UM

__all__ = [
    "SHAPE_KEYS",
    "ConvergenceRow",
    "ConvergenceTable",
    "convergence_markdown",
    "plot_convergence",
    "width_label",
    "write_convergence_csv",
]

SHAPE_KEYS = ("aspect_ratio", "reduced_volume", "flatness_top", "flatness_bottom", "up_down_asymmetry")
"""Shape keys drawn by :func:`plot_convergence` besides the energies (keys ending in ``_energy_J``)."""


def width_label(b: float) -> str:
    """Column header of a width, e.g. ``b=5e-07`` (b in m, 12 significant digits)."""
    return f"b={b:.12g}"


@dataclass(frozen=True)
class ConvergenceRow:
    """One quantity across the widths.

    Attributes:
        key: the summary key (its unit is in the name, e.g. ``_J``, ``_m2``).
        values: its value at each width of the table, None where missing (failed run).
        extrapolated: the b -> 0 value, NaN when the extrapolation failed.
        order: the observed order p (or the assumed one, ``order_assumed``), NaN when unknown.
        order_assumed: True when ``order`` was assumed (two widths).
        note: why the extrapolation failed, or what it rests on ("" for a clean fit).
    """

    key: str
    values: tuple[float | None, ...]
    extrapolated: float
    order: float
    order_assumed: bool
    note: str

    @property
    def ok(self) -> bool:
        """Whether the extrapolation gave a value."""
        return math.isfinite(self.extrapolated)


@dataclass(frozen=True)
class ConvergenceTable:
    """The study's table.

    Attributes:
        title: what was run (a preset name or a config file).
        widths: the interface widths b, m, largest first.
        mesh_sizes: the element size set at each width, m.
        mesh_kind: ``uniform``, ``graded`` or ``adaptive``.
        mesh_key: the config key set to b / ``h_per_b`` (``mesh.h`` or ``mesh.h_interface``).
        h_per_b: widths per element, N in h = b / N.
        rows: one per numeric summary key.
        failed: the widths whose run failed, m.
    """

    title: str
    widths: tuple[float, ...]
    mesh_sizes: tuple[float, ...]
    mesh_kind: str
    mesh_key: str
    h_per_b: float
    rows: tuple[ConvergenceRow, ...]
    failed: tuple[float, ...] = ()

    def row(self, key: str) -> ConvergenceRow:
        """The row of ``key``.

        Raises:
            KeyError: no such row.
        """
        for row in self.rows:
            if row.key == key:
                return row
        raise KeyError(key)

    @property
    def columns(self) -> list[str]:
        """The CSV header: ``key``, one ``b=...`` per width, ``extrapolated``, ``order``, ``note``."""
        return ["key", *(width_label(b) for b in self.widths), "extrapolated", "order", "note"]


def _csv_number(value: float | None) -> str:
    return "" if value is None or math.isnan(value) else repr(float(value))


def write_convergence_csv(path: Path, table: ConvergenceTable) -> None:
    """Write ``convergence.csv`` atomically (full precision; blank for missing values and failed extrapolations).

    The ``order`` column holds numbers only; an assumed order is marked in ``note``.
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(table.columns)
    for row in table.rows:
        numbers = [_csv_number(v) for v in (*row.values, row.extrapolated, row.order)]
        writer.writerow([row.key, *numbers, row.note])
    atomic_write_text(path, buffer.getvalue())


def _md_number(value: float | None) -> str:
    return "" if value is None or math.isnan(value) else f"{value:.6g}"


def convergence_markdown(table: ConvergenceTable) -> str:
    """``convergence.md``: the resolution (mesh kind, h/b, each b and h), the table and a note per failed key."""
    h_per_b = f"{table.h_per_b:.6g}"
    sizes = ", ".join(f"{b:.6g} m (h = {h:.6g} m)" for b, h in zip(table.widths, table.mesh_sizes, strict=True))
    failed = ", ".join(f"{b:.6g} m" for b in table.failed) or "none"
    lines = [
        f"# Sharp-interface limit: {table.title}",
        "",
        f"Resolution: {table.mesh_kind} mesh, h/b = {1.0 / table.h_per_b:.6g} ({table.mesh_key} = b / {h_per_b}).",
        f"Widths b: {sizes}. Failed runs: {failed}.",
        "Extrapolated: f0 of f(b) = f0 + c b^p through the three smallest widths with a value (two: p assumed).",
        "",
        "| " + " | ".join(table.columns[:-1]) + " |",
        "|---" * (len(table.columns) - 1) + "|",
    ]
    for row in table.rows:
        order = _md_number(row.order) + (" (assumed)" if row.order_assumed else "")
        cells = [f"`{row.key}`", *(_md_number(v) for v in row.values), _md_number(row.extrapolated), order]
        lines.append("| " + " | ".join(cells) + " |")
    failures = [row for row in table.rows if not row.ok]
    if failures:
        lines += ["", "## Extrapolation failed", ""]
        lines += [f"- `{row.key}`: {row.note}" for row in failures]
    return "\n".join(lines) + "\n"


def _plotted_keys(table: ConvergenceTable, keys: Sequence[str] | None) -> list[str]:
    if keys is not None:
        return list(keys)
    return [row.key for row in table.rows if row.key.endswith("_energy_J") or row.key in SHAPE_KEYS]


def plot_convergence(
    table: ConvergenceTable, keys: Sequence[str] | None = None, relative: bool = True, ax: Any = None
) -> Any:
    """Log-log error against the interface width: |f(b) - f0| (over |f0| with ``relative``) for each key.

    Keys whose extrapolation failed, or whose error is zero at every width, are left out.

    Args:
        table: the study's table.
        keys: the rows to draw; default the energies (``*_energy_J``) and :data:`SHAPE_KEYS`.
        relative: divide by |f0| (keys with f0 = 0 are left out), so quantities of different units share
            the axes.
        ax: the Axes to draw on (default a new figure).

    Returns:
        The Axes.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4))
    drawn = 0
    for key in _plotted_keys(table, keys):
        row = table.row(key)
        if not row.ok or (relative and row.extrapolated == 0.0):
            continue
        scale = abs(row.extrapolated) if relative else 1.0
        pairs = [(b, v) for b, v in zip(table.widths, row.values, strict=True) if v is not None]
        points = [(b, e) for b, e in ((b, abs(v - row.extrapolated) / scale) for b, v in pairs) if e > 0.0]
        if not points:
            continue
        b, err = np.array(points).T
        order = f"p = {row.order:.2g}" + (" assumed" if row.order_assumed else "")
        ax.loglog(b * UM, err, "o-", ms=4, lw=1, label=f"{key} ({order})")
        drawn += 1
    if drawn:
        b = np.array(table.widths) * UM
        ax.loglog(b, (b / b[0]) ** 2 * ax.get_ylim()[1] * 0.5, "k--", lw=0.8, label="slope 2")
        ax.legend(fontsize=6)
    else:
        ax.text(0.5, 0.5, "no key extrapolated", transform=ax.transAxes, ha="center")
    ax.xaxis.set_major_locator(FixedLocator([b * UM for b in table.widths]))
    ax.xaxis.set_major_formatter(FormatStrFormatter("%.3g"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("interface width b (um)")
    ax.set_ylabel("|f(b) - f0| / |f0|" if relative else "|f(b) - f0|")
    ax.grid(True, which="both", lw=0.3)
    return ax
