"""Benchmark: cell-case1 from the initial sphere to equilibrium on the paper mesh (40 x 80 Q2).

Prints wall time, steps, rejections, Newton iterations, factorizations and peak memory for each
scheme requested, side by side, and the differences of the equilibrium observables against the
first mode (the reference). Every mode after the first runs ``--repeat`` times (default 3) and its median wall
time is compared. Run: ``python benchmarks/case1.py [--scheme reference fast] [--repeat 3] [--set k=v ...]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import sys
import time

import numpy as np

import electrovesicle as ev
from electrovesicle.model.config_io import apply_overrides

COMPARED = (
    "bending_energy_J",
    "area_functional_m2",
    "volume_functional_m3",
    "osmotic_pressure_Pa",
    "surface_tension_N_per_m",
    "aspect_ratio",
)


def _at_time(history: list[dict[str, float]], reference_row: dict[str, float]) -> dict[str, float]:
    """Relative differences of a history interpolated at the reference's final time to the reference's row."""
    t = np.array([row["time_s"] for row in history])
    out = {}
    for key in COMPARED:
        value = float(np.interp(reference_row["time_s"], t, np.array([row[key] for row in history])))
        out[key] = abs(value - reference_row[key]) / max(abs(reference_row[key]), 1e-300)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scheme", nargs="+", default=["reference", "fast"], choices=["reference", "paper", "fast"])
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--repeat", type=int, default=3, help="runs of every mode after the first (median)")
    args = parser.parse_args()
    rows = []
    walls: dict[str, list[float]] = {}
    runs = [(mode, 1 if i == 0 else max(1, args.repeat)) for i, mode in enumerate(args.scheme)]
    for mode in [mode for mode, count in runs for _ in range(count)]:
        config = apply_overrides(ev.load_preset("cell-case1"), [*args.overrides, f"time.scheme={mode}"])
        cpu_before = time.process_time()
        result = ev.run(config)
        cpu = time.process_time() - cpu_before
        s = result.stats
        walls.setdefault(mode, []).append(s.wall_time_s)
        if len(walls[mode]) == 1:
            rows.append((mode, result))
        print(
            json.dumps(
                {
                    "scheme": mode,
                    "wall_time_s": round(s.wall_time_s, 2),
                    "cpu_time_s": round(cpu, 2),
                    "load_average_1min": round(os.getloadavg()[0], 2),
                    "steps": s.steps,
                    "rejected": s.rejected_steps,
                    "newton_iterations": s.newton_iterations,
                    "factorizations": s.factorizations,
                    "status": result.status,
                    "t_end_s": result.summary["time"],
                    "peak_rss_MB_so_far": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
                    "F_bm_eV": result.summary["bending_energy_J"] / 1.602176634e-19,
                }
            ),
            flush=True,
        )
    reference = rows[0][1].summary
    for mode, result in rows[1:]:
        diffs = {k: abs(result.summary[k] - reference[k]) / max(abs(reference[k]), 1e-300) for k in COMPARED}
        median = statistics.median(walls[mode])
        ratio = rows[0][1].stats.wall_time_s / median
        summary = {
            "compare": f"{rows[0][0]} vs {mode}",
            f"{mode}_wall_times_s": [round(w, 2) for w in walls[mode]],
            f"{mode}_median_wall_s": round(median, 2),
            "speed_up": round(ratio, 2),
            "relative_diff": diffs,
            "same_shape_class": result.summary["shape_class"] == reference["shape_class"],
            # gamma is ~0 at this equilibrium: also relative to the bending tension scale k / R0^2
            "surface_tension_diff_over_k_by_R0sq": abs(
                result.summary["surface_tension_N_per_m"] - reference["surface_tension_N_per_m"]
            )
            / (result.config.membrane.k / result.config.geometry.R0**2),
            # the equilibrium stop comes at different simulated times; gamma still drifts there
            "relative_diff_at_reference_end_time": _at_time(result.history, rows[0][1].history[-1]),
        }
        print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
