"""One simulation: the time loop (driver) and a run with its stops, run folder and checkpoints."""
