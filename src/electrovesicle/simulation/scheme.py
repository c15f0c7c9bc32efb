"""The stepper and step controller of ``time.scheme``, and the first step size."""

from __future__ import annotations

import logging

import numpy as np

from ..fem.core.problem import PhaseFieldProblem
from ..observe.records import RunStats
from ..stepping.controller import ErrorController, PaperController, initial_step
from ..stepping.linear_solver import RefreshPolicy, resolve_solver, saddle_point_solver
from ..stepping.stepper import BDFStepper, SolverState

__all__ = ["FAST_CONTRACTION", "FAST_NEWTON_FRACTION", "first_step", "make_scheme"]

log = logging.getLogger(__name__)

FAST_NEWTON_FRACTION = 0.1
"""The fast scheme's Newton tolerance is at most this fraction of ``time.rtol`` (SUNDIALS IDA uses 0.33)."""
FAST_CONTRACTION = 0.7
"""The fast scheme refreshes its kept Jacobian when an iteration contracts by less than this (paper scheme 0.3).

A refresh (assembly + numerical factorization, 0.23-0.43 s) costs as much as 5-7 Newton iterations on a kept
factorization, so a slow but converging iteration is cheaper; measured in docs/performance.md (Case I 12.2 s
-> 10.1 s, a 20 kV/m ramp level 44.8 s -> 35.0 s; 0.9 gives the same as 0.7, the remaining-iterations rule
then decides)."""


def make_scheme(problem: PhaseFieldProblem) -> tuple[BDFStepper, PaperController | ErrorController]:
    """The stepper and step controller of ``time.scheme`` (see :class:`TimeControl`).

    reference: paper estimate and rule, full Newton, UMFPACK; paper: the same with one factorization
    per solve; fast: predictor estimate, the step controller of ``time.step_controller`` (predictive by default),
    factorization kept across solves and steps.
    """
    tc, nd = problem.config.time_control, problem.nd
    args = (problem, tc.order, tc.newton_tol, tc.newton_max_iter, tc.shrink)
    paper_rule = PaperController(tc.rtol, tc.grow_below, tc.grow, tc.shrink, nd.dt_min, nd.dt_max)
    if tc.scheme == "reference":
        return BDFStepper(*args, "paper", RefreshPolicy(every_iteration=True), "umfpack"), paper_rule
    solver = resolve_solver(tc.linear_solver)
    if tc.linear_solver != "umfpack" and problem.config.dynamics.kind == "stokes":
        solver = saddle_point_solver()  # "pardiso" too: the fast one would refactor with safeguards every time
    if tc.scheme == "paper":
        return BDFStepper(*args, "paper", RefreshPolicy(per_solve=True), solver), paper_rule
    newton_tol = min(tc.fast_newton_tol, FAST_NEWTON_FRACTION * tc.rtol)  # below the local error test
    fast_args = (problem, tc.order, newton_tol, tc.newton_max_iter, tc.shrink)
    stepper = BDFStepper(*fast_args, "predictor", RefreshPolicy(per_solve=False, contraction=FAST_CONTRACTION), solver)
    predictive = tc.step_controller == "predictive"
    return stepper, ErrorController(
        tc.rtol, tc.safety, tc.max_growth, tc.failure_shrink, nd.dt_min, nd.dt_max, predictive
    )


def first_step(stepper: BDFStepper, state: SolverState, problem: PhaseFieldProblem, stats: RunStats) -> float:
    """``time.dt0``, or the step :func:`~electrovesicle.stepping.controller.initial_step` picks from trial solves
    (solver units; their Newton iterations and factorizations are counted in ``stats``)."""
    nd, tc = problem.nd, problem.config.time_control
    if nd.dt0 is not None:
        return nd.dt0

    def change(dt: float) -> float | None:
        delta, newton = stepper.trial_change(state, dt)
        stats.newton_iterations += newton.iterations
        stats.factorizations += newton.factorizations
        return delta

    guess = float(np.sqrt(nd.dt_min * nd.dt_max))
    dt = initial_step(change, tc.rtol, tc.shrink, tc.safety, nd.dt_min, nd.dt_max, guess)
    log.debug("first step %.3g s", dt * problem.scales.time)
    return dt
