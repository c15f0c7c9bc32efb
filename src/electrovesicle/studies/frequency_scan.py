"""Shape vs AC frequency in the "maxwell" model: ``electrovesicle frequency-scan`` (docs/model.md §12).

Each frequency has field.model = "maxwell", field.frequency = f, field.E0 = E0. Method "flow" runs the gradient flow
to equilibrium or t_end from the configured initial state; method "static" solves for the flow's fixed point
directly (:mod:`electrovesicle.stepping.equilibrium`; much cheaper, no stability check), continuing from the
previous frequency's equilibrium on one mesh. The scan
folder receives ``frequency_scan.csv`` (one row per frequency: shape class, aspect ratio, reduced volume,
multipliers, the sharp-interface traction P2 amplitude of the sphere) and ``frequency_scan.png`` (aspect ratio
vs frequency, markers by shape class, with the sharp prolate-oblate transition frequency of validation.md §9).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..fem.maxwell_potential import LeakyMedia
from ..fem.maxwell_stress import sharp_sphere_traction, sharp_transition_frequency
from ..io.output import atomic_write_text
from ..model.parameters import Config, ConfigError

__all__ = ["FrequencyScan", "parse_frequencies", "run_frequency_scan", "plot_frequency_scan"]

log = logging.getLogger(__name__)
MAX_POINTS = 100
COLUMNS = (
    "frequency_Hz",
    "E0_V_per_m",
    "status",
    "shape_class",
    "aspect_ratio",
    "reduced_volume",
    "osmotic_pressure_Pa",
    "surface_tension_N_per_m",
    "sharp_traction_P2_Pa",
    "time_s",
)
MARKERS = {"prolate": "^", "oblate": "v", "sphere": "o", "drum": "s", "cylinder": "D", "asymmetric": "x"}


@dataclass
class FrequencyScan:
    rows: list[dict[str, Any]]
    transition_Hz: float  # sharp theory (nan if none)


def parse_frequencies(text: str, log_spacing: bool) -> list[float]:
    """``START:STOP:N`` (Hz, N points, STOP included; geometric spacing with ``log_spacing``)."""
    try:
        start_s, stop_s, count_s = text.split(":")
        start, stop, count = float(start_s), float(stop_s), int(count_s)
        if count < 1 or count > MAX_POINTS or start < 0 or stop < start or (log_spacing and start <= 0):
            raise ValueError
    except ValueError:
        raise ConfigError(
            f"--f {text!r}: expected START:STOP:N with 0 <= START <= STOP (START > 0 with --log) and 1 <= N <= "
            f"{MAX_POINTS}"
        ) from None
    if count == 1:
        return [start]
    values = np.geomspace(start, stop, count) if log_spacing else np.linspace(start, stop, count)
    return [float(v) for v in values]


def _config_at(base: Config, frequency: float, E0: float) -> Config:
    field = dataclasses.replace(base.field, model="maxwell", frequency=frequency, E0=E0)
    return dataclasses.replace(base, field=field)


class _Relaxation:
    """The equilibrium at one frequency after another.

    Method "static" solves every frequency on the mesh of the first (built around the initial shape, which the
    weak-field equilibria stay near) from the last converged equilibrium (continuation in frequency); a solve that
    fails from there is repeated from the initial state. The constraint targets are the initial shape's at every
    frequency. With ``warm_start`` False each frequency starts from the initial state on a mesh of its own.
    """

    def __init__(self, method: str, warm_start: bool) -> None:
        self.method, self.warm_start = method, warm_start
        self.layout: Any = None
        self.mesh: Any = None
        self.last: np.ndarray | None = None  # the last converged equilibrium (solver units)
        self.steep = False  # a solve from the previous equilibrium needed pseudo time: so will the next ones

    def __call__(self, config: Config) -> tuple[str, str, dict[str, float]]:
        """(status, shape class, observables) of the equilibrium of ``config``."""
        if self.method == "flow":
            from ..observe.observers import SteadyStateStop
            from ..simulation.driver import simulate

            result = simulate(config, [SteadyStateStop.from_config(config)])
            return result.status, result.snapshot.shape_class, result.history[-1]
        from ..fem.problem import PhaseFieldProblem
        from ..observe.observables import observe
        from ..stepping.equilibrium import solve_equilibrium

        problem = PhaseFieldProblem(config, self.layout, self.mesh)
        initial = problem.initial_state()  # sets the targets: the initial shape's area and volume
        if self.last is None:
            eq = solve_equilibrium(problem, initial)
        else:  # once plain Newton has failed from a neighbouring equilibrium, later ones most likely fail too
            eq = solve_equilibrium(problem, self.last, pseudo_first=self.steep)
            self.steep = self.steep or eq.pseudo_time
        if not eq.converged and self.last is not None:
            log.info(
                "f = %.4g Hz: no equilibrium from the previous one; again from the initial state",
                config.field.frequency,
            )
            eq = solve_equilibrium(problem, initial)
        if self.warm_start:
            self.layout, self.mesh = problem.layout, problem.mesh
            self.last = eq.u if eq.converged else None
        snapshot = observe(problem, eq.u)
        status = "equilibrium (direct)" if eq.converged else "failed: direct equilibrium did not converge"
        return status, snapshot.shape_class, {**snapshot.values, "time_s": float("nan")}


def run_frequency_scan(
    base: Config, frequencies: list[float], E0: float, out: Path, method: str = "flow", warm_start: bool = True
) -> FrequencyScan:
    """Relax at each frequency; write CSV and figure into ``out`` (created). E0 in V/m (amplitude).

    Args:
        method: "flow" (gradient flow to equilibrium or t_end) or "static" (direct equilibrium).
        warm_start: with "static", solve each frequency on the first one's mesh from the previous equilibrium
            (:class:`_Relaxation`); False starts every frequency from the initial state on its own mesh.
    """
    if method not in ("flow", "static"):
        raise ConfigError(f"--method {method!r}: allowed 'flow', 'static'")
    out.mkdir(parents=True, exist_ok=True)
    media = LeakyMedia.from_config(base)
    R0 = base.geometry.R0
    tension = base.field.tangential_stress == "tension"  # the sharp theory of the same membrane mechanics
    rows: list[dict[str, Any]] = []
    relax = _Relaxation(method, warm_start)
    for frequency in frequencies:
        status, shape_class, last = relax(_config_at(base, frequency, E0))
        rows.append(
            {
                "frequency_Hz": frequency,
                "E0_V_per_m": E0,
                "status": status,
                "shape_class": shape_class,
                "aspect_ratio": last["aspect_ratio"],
                "reduced_volume": last["reduced_volume"],
                "osmotic_pressure_Pa": last["osmotic_pressure_Pa"],
                "surface_tension_N_per_m": last["surface_tension_N_per_m"],
                "sharp_traction_P2_Pa": sharp_sphere_traction(R0, E0, media.with_frequency(frequency), tension)[1],
                "time_s": last["time_s"],
            }
        )
        log.info("f = %.4g Hz: %s, aspect %.4f", frequency, rows[-1]["shape_class"], rows[-1]["aspect_ratio"])
        _write_csv(out / "frequency_scan.csv", rows)
    scan = FrequencyScan(rows, sharp_transition_frequency(R0, media, tension=tension))
    plot_frequency_scan(scan, out / "frequency_scan.png", title=_title(base, E0))
    return scan


def _title(base: Config, E0: float) -> str:
    m = base.media
    stress = "tension" if base.field.tangential_stress == "tension" else "normal traction only"
    return f"sigma_i/sigma_o = {m.sigma_i / m.sigma_o:g}, E0 = {E0:g} V/m (maxwell model, {stress})"


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(COLUMNS))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())


def plot_frequency_scan(scan: FrequencyScan, path: Path, title: str = "") -> None:
    """Aspect ratio vs frequency (log axis), marker = shape class (open: not converged); sharp transition dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.0, 3.4), dpi=100)
    f = np.array([row["frequency_Hz"] for row in scan.rows])
    aspect = np.array([row["aspect_ratio"] for row in scan.rows])
    positive = f > 0
    ax.plot(f[positive], aspect[positive], "-", color="0.6", lw=1)
    for row in scan.rows:
        if row["frequency_Hz"] > 0:
            marker = MARKERS.get(row["shape_class"], "o")
            failed = str(row["status"]).startswith("failed")
            ax.plot(row["frequency_Hz"], row["aspect_ratio"], marker, color="k", ms=6, mfc="none" if failed else "k")
    if any(str(row["status"]).startswith("failed") for row in scan.rows):
        ax.plot([], [], "o", color="k", mfc="none", label="not converged")
    for name, marker in MARKERS.items():
        if any(row["shape_class"] == name for row in scan.rows):
            ax.plot([], [], marker, color="k", label=name)
    ax.axhline(1.0, color="0.8", lw=0.8)
    if math.isfinite(scan.transition_Hz):
        ax.axvline(scan.transition_Hz, color="tab:red", ls="--", lw=1, label="sharp t2 = 0")
    ax.set_xscale("log")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("aspect ratio (z / diameter)")
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=7, frameon=False)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
