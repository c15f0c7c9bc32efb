"""Benchmark: ``reproduce`` one target after the other beside the same targets' jobs at once on a local Dask cluster.

Both candidates run in this invocation, one after the other, into folders of their own: ``reproduce TARGET`` as it
runs by default, then with ``workers`` worker processes. For each: the invocation's wall time and the tables' times
summed (per target its wall time, or on the cluster the runs' solver time), and whether every table row (all but the
wall-time line) is the same in both. Quick (coarse meshes, 20 s of flow per run, as CI) unless ``--full``. Run:
``python benchmarks/reproduce_cluster.py [--target all] [--workers 2] [--mesh both] [--full] [--out DIR]``.
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

from electrovesicle.studies.reproduce import reproduce


def _rows(table: str) -> list[str]:
    return [line for line in table.splitlines() if not line.startswith("Wall time")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", default="all")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--mesh", default="both", choices=["both", "paper", "converged"])
    parser.add_argument("--full", action="store_true", help="full resolution instead of --quick")
    parser.add_argument("--out", default="runs/reproduce-cluster")
    args = parser.parse_args()
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    tables = {}
    for name, workers in (("one after the other", None), (f"{args.workers} workers", args.workers)):
        start = time.perf_counter()
        results = reproduce(
            args.target, out / name.replace(" ", "-"), quick=not args.full, mesh=args.mesh, workers=workers
        )
        wall = time.perf_counter() - start
        tabled = sum(r.wall_time_s for r in results)  # per target: its wall time, or on the cluster its solver time
        tables[name] = [row for r in results for row in _rows(r.table)]
        failed = [r.name for r in results if r.failed]
        print(
            f"{name}: {len(results)} targets {wall:.1f} s wall; tables' times summed {tabled:.1f} s; failed: {failed}"
        )
    first, second = tables.values()
    print(f"tables row for row the same: {first == second} ({len(first)} rows)")


if __name__ == "__main__":
    main()
