"""The self-describing run folder, written as the run goes (an observer).

Layout: ``config.toml`` (resolved), ``status.json``, ``history.csv`` (one row per accepted step,
SI columns, flushed every row), ``fields/`` (VTK series of C and P for ParaView, and the final
state in HDF5), ``figures/`` (PNG and GIF), ``summary.json`` (written atomically at the end).
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import ngsolve as ng
import numpy as np

from . import __version__, plotting
from .config_io import dump_toml
from .observables import Snapshot
from .parameters import ConfigError
from .state_io import STATE_FILE, save_state

__all__ = ["RunFolder", "prepare_run_dir", "write_json_atomic"]

MAX_GIF_FRAMES = 60
CONTOURS_SHOWN = 8


def write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    """Write JSON through a temporary file in the same folder, fsync, rename."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        json.dump(data, f, indent=2, allow_nan=False)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def prepare_run_dir(path: Path, overwrite: bool = False) -> None:
    """Refuse a non-empty folder unless ``overwrite``; create it otherwise."""
    if path.exists() and not path.is_dir():
        raise ConfigError(f"--out {path}: exists and is not a folder")
    if path.is_dir() and any(path.iterdir()) and not overwrite:
        raise ConfigError(f"--out {path}: folder is not empty; choose another or pass --overwrite")
    path.mkdir(parents=True, exist_ok=True)


class RunFolder:
    """Observer writing the run folder.

    Args:
        path: the folder (see :func:`prepare_run_dir`).
        every: write fields and an animation frame every N accepted steps.
    """

    def __init__(self, path: Path, every: int) -> None:
        self.path = Path(path)
        self.every = every
        self._csv: Any = None
        self._writer: Any = None
        self._vtk: Any = None
        self._frames: list[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self._contours: list[tuple[float, np.ndarray]] = []
        self._count = 0

    def initialize(self, context: Any) -> None:
        (self.path / "fields").mkdir(parents=True, exist_ok=True)
        (self.path / "figures").mkdir(exist_ok=True)
        (self.path / "config.toml").write_text(dump_toml(context.config))
        write_json_atomic(self.path / "status.json", {"status": "running", "version": __version__})
        self._csv = open(self.path / "history.csv", "w", newline="")
        self._writer = csv.DictWriter(self._csv, fieldnames=list(context.history[0].keys()))
        self._writer.writeheader()
        problem = context.problem
        C, P = problem.solution.components[0], problem.solution.components[1]
        self._vtk = ng.VTKOutput(
            ma=problem.mesh, coefs=[C, P], names=["C", "P"], filename=str(self.path / "fields" / "fields"),
            subdivision=1,
        )

    def handle(self, context: Any, snapshot: Snapshot) -> str | None:
        rec = context.history[-1]
        self._writer.writerow(rec)
        self._csv.flush()
        if self._count % self.every == 0:
            self._write_fields(context, snapshot)
        self._count += 1
        return None

    def _write_fields(self, context: Any, snapshot: Snapshot) -> None:
        t = context.history[-1]["time_s"]
        context.problem.set_solution(context.state.u)
        self._vtk.Do(time=t)
        self._contours.append((t, snapshot.contour))
        if len(self._frames) < MAX_GIF_FRAMES:
            self._frames.append((t, snapshot.grid_r, snapshot.grid_z, snapshot.C_grid, snapshot.contour))

    def finalize(self, context: Any, result: Any) -> None:
        self._csv.close()
        snapshot = result.snapshot
        t_end = result.history[-1]["time_s"]
        if not self._contours or self._contours[-1][0] != t_end:
            self._write_fields(context, snapshot)
        save_state(self.path / STATE_FILE, result.problem, t_end, result.state.u)
        self._figures(result)
        write_json_atomic(self.path / "summary.json", result.summary)
        state = "finished" if not result.status.startswith("failed") else "failed"
        write_json_atomic(self.path / "status.json", {"status": state, "reason": result.status, "version": __version__})

    def _figures(self, result: Any) -> None:
        fig_dir = self.path / "figures"
        s = result.snapshot
        ax = plotting.plot_phase_field(s.grid_r, s.grid_z, s.C_grid, s.contour, title="C at the end")
        ax.figure.savefig(fig_dir / "phase_field.png", dpi=110, bbox_inches="tight")
        plt.close(ax.figure)
        picks = np.unique(np.linspace(0, len(self._contours) - 1, CONTOURS_SHOWN).round().astype(int))
        ax = plotting.plot_contours([self._contours[i] for i in picks])
        ax.figure.savefig(fig_dir / "contours.png", dpi=110, bbox_inches="tight")
        plt.close(ax.figure)
        axes = plotting.plot_histories(result.history)
        axes[0].figure.savefig(fig_dir / "histories.png", dpi=100)
        plt.close(axes[0].figure)
        plotting.save_animation(self._frames, fig_dir / "phase_field.gif")
