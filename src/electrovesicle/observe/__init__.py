"""Observation of a run: per-state observables, shape descriptors, the observers and stops, the summary."""
