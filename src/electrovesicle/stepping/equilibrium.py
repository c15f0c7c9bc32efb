"""Direct equilibrium of the gradient flow: Newton on the stationary residual (docs/model.md §12.5).

At a steady state dC/dt = 0, so the state solves R(u) = 0 with the BDF rate and history set to zero; the
multipliers dp and gamma keep their constraint rows. In the "maxwell" model the traction is lagged exactly as in
the flow (refreshed from the current state), so an outer fixed-point loop alternates "traction from u" and
"Newton for u at that traction" until the state stops changing. The result is the fixed point the flow relaxes to
(if it is stable, which this solve does not check), found in a few linear solves instead of thousands of steps.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..fem.problem import PhaseFieldProblem

__all__ = ["Equilibrium", "solve_equilibrium"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Equilibrium:
    u: np.ndarray
    converged: bool
    outer_iterations: int
    newton_iterations: int
    change: float  # max |C| change of the last outer iteration


def _newton(problem: PhaseFieldProblem, u: np.ndarray, tol: float, max_iter: int) -> tuple[np.ndarray, int, bool]:
    form = problem.residual_form()
    problem.rate.Set(0.0)
    problem.history.vec[:] = 0.0
    problem.set_solution(u)
    vec = problem.solution.vec
    residual, update = vec.CreateVector(), vec.CreateVector()
    free = problem.space.FreeDofs()
    for iteration in range(1, max_iter + 1):
        form.Apply(vec, residual)
        form.AssembleLinearization(vec)
        update.data = form.mat.Inverse(free, inverse="umfpack") * residual
        vec.data -= update
        step = float(np.max(np.abs(update.FV().NumPy()[: problem.n_scalar])))
        if not np.isfinite(step):
            return problem.get_solution(), iteration, False
        if step <= tol:
            return problem.get_solution(), iteration, True
    return problem.get_solution(), max_iter, False


def solve_equilibrium(
    problem: PhaseFieldProblem,
    u0: np.ndarray,
    tol: float = 1e-10,
    outer_tol: float = 1e-4,
    max_outer: int = 12,
    max_newton: int = 20,
) -> Equilibrium:
    """Stationary state near u0 (solver units), with the Maxwell traction iterated to self-consistency.

    Args:
        problem: the discretized problem (its target area and volume already set, e.g. by ``initial_state``).
        u0: starting state.
        tol: Newton tolerance on max |delta C|.
        outer_tol: stop the traction loop when max |C| changes by less than this.
        max_outer, max_newton: iteration limits.
    """
    u, newton_total, change = u0.copy(), 0, np.inf
    coupling = problem.maxwell
    for outer in range(1, max_outer + 1):
        if coupling is not None:
            coupling.update(u)
        new, iterations, ok = _newton(problem, u, tol, max_newton)
        newton_total += iterations
        if not ok:
            log.warning("equilibrium: Newton failed in outer iteration %d", outer)
            return Equilibrium(new, False, outer, newton_total, change)
        change = float(np.max(np.abs(problem.nodal_C(new) - problem.nodal_C(u))))
        u = new
        log.info("equilibrium: outer %d, %d Newton iterations, max |dC| %.2e", outer, iterations, change)
        if coupling is None or change < outer_tol:
            return Equilibrium(u, True, outer, newton_total, change)
    return Equilibrium(u, False, max_outer, newton_total, change)
