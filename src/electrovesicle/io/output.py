"""The self-describing run folder, written as the run goes (an observer).

Layout: ``config.toml`` (resolved), ``status.json``, ``history.csv`` (one row per accepted step,
SI columns, flushed every row), ``fields/`` (the VTK time series for ParaView, ``series.pvd`` over
``vtu/mesh{k}_step{n}.vtu`` with C, P and, with a field, phi and E (:mod:`electrovesicle.io.vtk_series`), the
C = 0 contours in ``contours.h5`` and the final state in HDF5), ``figures/`` (PNG and GIF), ``summary.json``
(written atomically at the end), ``environment.json`` (Python, platform and package versions of each invocation,
:mod:`electrovesicle.io.environment`).
"""

from __future__ import annotations

import csv
import json
import os
import shutil
from pathlib import Path
from typing import Any

import h5py
import matplotlib.pyplot as plt
import numpy as np

from .._version import __version__
from ..model.config_io import dump_toml
from ..model.parameters import ConfigError
from ..observe.observables import Snapshot
from . import plotting
from .atomic import atomic_write_text, write_json_atomic
from .environment import ENVIRONMENT_FILE, software_environment
from .state_io import STATE_FILE, save_state
from .vtk_series import VTKSeries

__all__ = ["RunFolder", "atomic_write_text", "prepare_run_dir", "write_json_atomic"]

MAX_GIF_FRAMES = 60
CONTOURS_SHOWN = 8


def prepare_run_dir(path: Path, overwrite: bool = False) -> None:
    """Refuse a non-empty folder unless ``overwrite`` (then empty it); create it otherwise."""
    if path.exists() and not path.is_dir():
        raise ConfigError(f"--out {path}: exists and is not a folder")
    if path.is_dir() and any(path.iterdir()):
        if not overwrite:
            raise ConfigError(f"--out {path}: folder is not empty; choose another, pass --resume or --overwrite")
        for child in path.iterdir():
            shutil.rmtree(child) if child.is_dir() else child.unlink()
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
        self._vtk: VTKSeries | None = None
        self._frames: list[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self._contours: list[tuple[float, np.ndarray]] = []

    def initialize(self, context: Any) -> None:
        (self.path / "fields").mkdir(parents=True, exist_ok=True)
        (self.path / "figures").mkdir(exist_ok=True)
        self._vtk = VTKSeries(self.path / "fields")
        if context.resumed:
            self._reload_outputs()
            t = context.history[-1]["time_s"]
            self._vtk.resume(t)
            if context.stats.steps % self.every == 0 and all(e.time != t for e in self._vtk.entries):
                # killed between the checkpoint's history row and its snapshot: write the snapshot now
                self._vtk.write(context.problem, context.state.u, t, context.stats.steps)
        else:
            atomic_write_text(self.path / "config.toml", dump_toml(context.config))
        write_json_atomic(self.path / "status.json", {"status": "running", "version": __version__})
        self._record_environment(bool(context.resumed))
        self._open_history(context.history if context.resumed else [])

    def _record_environment(self, resumed: bool) -> None:
        """Append this invocation to ``environment.json`` (``{"invocations": [...]}``; a fresh run starts the list)."""
        path = self.path / ENVIRONMENT_FILE
        earlier: list[Any] = []
        if resumed and path.is_file():
            try:
                earlier = list(json.loads(path.read_text())["invocations"])
            except (ValueError, TypeError, KeyError):  # torn or foreign: kept aside, not lost
                path.replace(path.with_name(path.name + ".unreadable"))
        write_json_atomic(path, {"invocations": [*earlier, software_environment(resumed)]})

    def _open_history(self, rows: list[dict[str, float]]) -> None:
        """(Re)write history.csv with ``rows`` atomically, then keep it open for appending."""
        path = self.path / "history.csv"
        if rows:
            tmp = path.with_name(path.name + ".tmp")
            with open(tmp, "w", newline="") as f:
                writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
                writer.writeheader()
                writer.writerows(rows)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
        self._csv = open(path, "a" if rows else "w", newline="")  # noqa: SIM115 (closed in finalize)
        self._writer = None

    def _reload_outputs(self) -> None:
        """Contours and animation frames written before an interruption (a torn file is set aside)."""
        path = self.path / "fields" / "contours.h5"
        if not path.is_file():
            return
        try:
            with h5py.File(path, "r") as f:
                r, z = np.array(f["grid_r"]), np.array(f["grid_z"])
                for name in sorted(k for k in f if k.isdigit()):
                    g = f[name]
                    t = float(g.attrs["time_s"])
                    self._contours.append((t, np.array(g["contour"])))
                    if "C" in g:
                        self._frames.append((t, r, z, np.array(g["C"], dtype=float), np.array(g["contour"])))
        except (OSError, KeyError):
            os.replace(path, path.with_name("contours.h5.unreadable"))
            self._contours, self._frames = [], []

    def handle(self, context: Any, snapshot: Snapshot) -> str | None:
        rec = context.history[-1]
        if self._writer is None:
            self._writer = csv.DictWriter(self._csv, fieldnames=list(rec.keys()))
            if self._csv.tell() == 0:
                self._writer.writeheader()
        self._writer.writerow(rec)
        self._csv.flush()
        if context.stats.steps % self.every == 0:
            self._write_fields(context, snapshot)
        return None

    def _write_fields(self, context: Any, snapshot: Snapshot) -> None:
        t = context.history[-1]["time_s"]
        assert self._vtk is not None, "initialize() first"
        self._vtk.write(context.problem, context.state.u, t, context.stats.steps)  # the problem of now (remeshing)
        keep_frame = len(self._frames) < MAX_GIF_FRAMES
        with h5py.File(self.path / "fields" / "contours.h5", "a") as f:
            if "grid_r" not in f:
                f["grid_r"], f["grid_z"] = snapshot.grid_r, snapshot.grid_z
            g = f.create_group(f"{len(self._contours):06d}")
            g.attrs["time_s"] = t
            g["contour"] = snapshot.contour
            g["contour"].attrs["columns"] = "r (m), z (m)"
            if keep_frame:
                g["C"] = snapshot.C_grid.astype(np.float32)
        self._contours.append((t, snapshot.contour))
        if keep_frame:
            self._frames.append((t, snapshot.grid_r, snapshot.grid_z, snapshot.C_grid, snapshot.contour))

    def finalize(self, context: Any, result: Any) -> None:
        self._csv.close()
        snapshot = result.snapshot
        t_end = result.history[-1]["time_s"]
        if not self._contours or self._contours[-1][0] != t_end:
            self._write_fields(context, snapshot)
        save_state(self.path / STATE_FILE, result.problem, t_end, result.state.u)
        self._save_final_grid(result)
        self._figures(result)
        write_json_atomic(self.path / "summary.json", result.summary)
        state = "finished" if not result.status.startswith("failed") else "failed"
        write_json_atomic(self.path / "status.json", {"status": state, "reason": result.status, "version": __version__})

    def _save_final_grid(self, result: Any) -> None:
        """C and phi of the final state on the sampling grid (m, V), for montages of ramps and sweeps."""
        s = result.snapshot
        rr, zz = np.meshgrid(s.grid_r, s.grid_z)
        length = result.problem.scales.length
        phi = result.problem.sample_potential(result.state.u, rr.ravel() / length, zz.ravel() / length)
        tmp = self.path / "fields" / "final_grid.h5.tmp"
        with h5py.File(tmp, "w") as f:
            f["grid_r"], f["grid_z"], f["C"] = s.grid_r, s.grid_z, s.C_grid
            f["phi"] = phi.reshape(rr.shape)
            f["contour"] = s.contour
        os.replace(tmp, self.path / "fields" / "final_grid.h5")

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
        ax = plotting.plot_interface_width(s.contour, s.widths, result.config.phase_field.b)
        ax.figure.savefig(fig_dir / "interface_width.png", dpi=100, bbox_inches="tight")
        plt.close(ax.figure)
        axes = plotting.plot_histories(result.history)
        axes[0].figure.savefig(fig_dir / "histories.png", dpi=100)
        plt.close(axes[0].figure)
        plotting.save_animation(self._frames, fig_dir / "phase_field.gif")
