"""Benchmark: cost growth of Case I to equilibrium over the mesh-study meshes, and peak memory.

Runs ``cell-case1`` (fast scheme) from the initial sphere to equilibrium on the three meshes of the
``mesh-study`` target (h = 0.6, 0.5, 0.375 um: 50 x 100, 60 x 120, 80 x 160 Q2 elements), each in its own
process so that its peak RSS is its own, and fits wall = a N^p over the number of unknowns N (log-log least
squares) on the median wall time of ``--repeat`` runs per mesh (default 3). The runs go in rounds over the meshes
(h1, h2, h3, h1, ...), so that a change of the machine's speed during the benchmark affects every mesh alike.
Run: ``python benchmarks/scaling.py [--h 6e-7 5e-7 3.75e-7] [--repeat 3] [--set k=v ...]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

import numpy as np

MESH_STUDY_H = (6.0e-7, 5.0e-7, 3.75e-7)


def child(h: float, overrides: list[str]) -> None:
    import electrovesicle as ev
    from electrovesicle.model.config_io import apply_overrides

    config = apply_overrides(ev.load_preset("cell-case1"), [*overrides, "mesh.kind=uniform", f"mesh.h={h!r}"])
    cpu_before = time.process_time()
    result = ev.run(config)
    s = result.stats
    row = {
        "h_m": h,
        "unknowns": int(result.problem.space.ndof),
        "elements": int(result.problem.mesh.ne),
        "wall_time_s": round(s.wall_time_s, 2),
        "cpu_time_s": round(time.process_time() - cpu_before, 2),
        "steps": s.steps,
        "rejected": s.rejected_steps,
        "newton_iterations": s.newton_iterations,
        "factorizations": s.factorizations,
        "status": result.status,
        "peak_rss_MB": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "load_average_1min": round(os.getloadavg()[0], 2),
        "F_bm_eV": result.summary["bending_energy_J"] / 1.602176634e-19,
    }
    print(json.dumps(row), flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--h", type=float, nargs="+", default=list(MESH_STUDY_H), help="mesh sizes (m)")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--repeat", type=int, default=3, help="runs per mesh (median)")
    parser.add_argument("--child", type=float, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        child(args.child, args.overrides)
        return 0
    runs: dict[float, list[dict]] = {h: [] for h in args.h}
    for _ in range(max(1, args.repeat)):
        for h in args.h:
            command = [sys.executable, __file__, "--child", repr(h)] + [f"--set={o}" for o in args.overrides]
            child_run = subprocess.run(command, capture_output=True, text=True)
            if child_run.returncode != 0:
                lines = child_run.stderr.strip().splitlines() or ["no message"]
                print(f"h = {h:g} m failed: {lines[-1]}", file=sys.stderr)
                return 1
            runs[h].append(json.loads(child_run.stdout.strip().splitlines()[-1]))
            print(json.dumps(runs[h][-1]), flush=True)
    rows = []
    for h in args.h:
        walls = [r["wall_time_s"] for r in runs[h]]
        rows.append({**runs[h][0], "wall_time_s": statistics.median(walls), "wall_times_s": walls})
        print(json.dumps({"h_m": h, "median_wall_s": rows[-1]["wall_time_s"], "wall_times_s": walls}), flush=True)
    if len(rows) >= 2:
        n = np.log([r["unknowns"] for r in rows])
        w = np.log([r["wall_time_s"] for r in rows])
        p, _ = np.polyfit(n, w, 1)
        per_step = np.log([r["wall_time_s"] / max(r["steps"] + r["rejected"], 1) for r in rows])
        p_step, _ = np.polyfit(n, per_step, 1)
        fit = {"fit": "median wall ~ N^p", "p": round(float(p), 3), "p_per_attempted_step": round(float(p_step), 3)}
        print(json.dumps(fit))
    return 0


if __name__ == "__main__":
    sys.exit(main())
