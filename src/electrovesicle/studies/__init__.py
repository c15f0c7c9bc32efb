"""Studies built on runs: ramps, reproduction of the paper, frequency scans, sweeps on Dask, diagrams."""
