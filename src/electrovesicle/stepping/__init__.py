"""Time stepping: variable-step BDF with Newton, step-size control, sparse factorizations, direct equilibrium."""
