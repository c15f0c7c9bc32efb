"""Input/output: the run folder, checkpoints, state files, reading runs back, figures and montages."""
