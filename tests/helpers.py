"""Helpers shared by the tests (and benchmarks/convergence.py): steps without error control, and a
finite-difference check of NGSolve's linearization."""

from __future__ import annotations

import ngsolve as ng
import numpy as np

from electrovesicle.fem.problem import PhaseFieldProblem
from electrovesicle.stepping.stepper import BDFStepper, SolverState, StepOutcome


def fixed_step(stepper: BDFStepper, state: SolverState, dt: float) -> StepOutcome:
    """Advance by dt with one solve and no error estimate (for order studies)."""
    u, stats = stepper.solve(state, dt)
    if not stats.converged:
        return StepOutcome(None, np.inf, False, stats.iterations, stats.factorizations, stats.reason)
    return StepOutcome(stepper._advance(state, dt, u), 0.0, True, stats.iterations, stats.factorizations)


def linearization_check(
    problem: PhaseFieldProblem, form: ng.BilinearForm, u: np.ndarray, direction: np.ndarray, eps: float = 1e-6
) -> float:
    """Relative difference between the NGSolve Jacobian and a central finite difference of R(u).

    Verifies NGSolve's automatic linearization.
    """
    vec = problem.solution.vec
    res_plus, res_minus, jv = vec.CreateVector(), vec.CreateVector(), vec.CreateVector()
    dvec = vec.CreateVector()
    dvec.FV().NumPy()[:] = direction
    problem.set_solution(u)
    form.AssembleLinearization(vec)
    jv.data = form.mat * dvec
    problem.set_solution(u + eps * direction)
    form.Apply(vec, res_plus)
    problem.set_solution(u - eps * direction)
    form.Apply(vec, res_minus)
    fd = (res_plus.FV().NumPy() - res_minus.FV().NumPy()) / (2 * eps)
    exact = jv.FV().NumPy()
    return float(np.linalg.norm(fd - exact)) / max(float(np.linalg.norm(exact)), 1e-300)
