"""Variable-step BDF stepping with Newton on the NGSolve linearization.

``BDFStepper.step(state, dt)`` returns a :class:`StepOutcome` with the new state and an error
estimate; it never decides about acceptance (that is :mod:`electrovesicle.controller`'s job)
and knows nothing of output. A failed Newton solve is reported as ``converged = False``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import ngsolve as ng
import numpy as np

from .problem import PhaseFieldProblem

__all__ = ["BDFStepper", "SolverState", "StepOutcome", "bdf_coefficients"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SolverState:
    """Accepted solution and the history BDF needs (solver units)."""

    t: float
    u: np.ndarray
    previous: tuple[tuple[float, np.ndarray], ...] = ()  # (t, u) of earlier accepted steps, newest first


@dataclass
class StepOutcome:
    """Result of one attempted step."""

    state: SolverState | None
    error: float
    converged: bool
    newton_iterations: int = 0
    factorizations: int = 0
    reason: str = ""


@dataclass
class NewtonStats:
    iterations: int = 0
    factorizations: int = 0
    converged: bool = False
    reason: str = ""
    history: list[float] = field(default_factory=list)


def bdf_coefficients(dt: float, past_steps: list[float], order: int) -> list[float]:
    """Variable-step BDF coefficients a_j with dC/dt ~ sum_j a_j C^{n+1-j}.

    Args:
        dt: the new step.
        past_steps: earlier step sizes, newest first.
        order: requested order; lowered to what the history allows.

    Returns:
        [a_0, a_1, ...] in 1/time.
    """
    if order >= 2 and past_steps:
        w = dt / past_steps[0]
        return [(1 + 2 * w) / ((1 + w) * dt), -(1 + w) / dt, w * w / ((1 + w) * dt)]
    return [1.0 / dt, -1.0 / dt]


class BDFStepper:
    """BDF-1/2 with Newton; the error estimate is the paper's dt vs 0.8 dt comparison (§5.1).

    Args:
        problem: the discretized problem.
        order: BDF order (1 or 2).
        newton_tol: Newton stops when max |delta C| is below this.
        newton_max_iter: iterations before the solve counts as failed.
        shrink: the comparison step is ``shrink * dt`` (paper: 0.8).
        newton: "full" (fresh Jacobian and factorization every iteration: the reference path) or
            "chord" (one factorization per solve, refreshed when an iteration contracts by less than
            ``CHORD_CONTRACTION``); both stop at the same tolerance.
    """

    CHORD_CONTRACTION = 0.3

    def __init__(
        self,
        problem: PhaseFieldProblem,
        order: int,
        newton_tol: float,
        newton_max_iter: int,
        shrink: float,
        newton: str = "full",
    ) -> None:
        self.problem = problem
        self.newton = newton
        self.order = order
        self.newton_tol = newton_tol
        self.newton_max_iter = newton_max_iter
        self.shrink = shrink
        self.form = problem.residual_form()
        self.freedofs = problem.space.FreeDofs()
        self._residual = problem.solution.vec.CreateVector()
        self._update = problem.solution.vec.CreateVector()

    def _prepare(self, state: SolverState, dt: float) -> np.ndarray:
        """Set the BDF coefficients and history for a step of size dt; return the predictor."""
        p = self.problem
        times = [state.t] + [t for t, _ in state.previous]
        past_steps = [times[i] - times[i + 1] for i in range(len(times) - 1)]
        coeffs = bdf_coefficients(dt, past_steps, self.order)
        states = [state.u] + [u for _, u in state.previous]
        hist = np.zeros(p.n_scalar)
        for a, u in zip(coeffs[1:], states, strict=False):
            hist += a * u[: p.n_scalar]
        p.rate.Set(coeffs[0])
        p.history.vec.FV().NumPy()[:] = hist
        if past_steps:
            return state.u + (dt / past_steps[0]) * (state.u - state.previous[0][1])
        return state.u.copy()

    def solve(self, state: SolverState, dt: float) -> tuple[np.ndarray, NewtonStats]:
        """One implicit step of size dt by full Newton (fresh Jacobian each iteration)."""
        p = self.problem
        guess = self._prepare(state, dt)
        p.set_solution(guess)
        vec = p.solution.vec
        stats = NewtonStats()
        n = p.n_scalar
        inverse = None
        size = np.inf
        for _ in range(self.newton_max_iter):
            self.form.Apply(vec, self._residual)
            res = self._residual.FV().NumPy()
            if not np.all(np.isfinite(res)):
                stats.reason = "non-finite residual"
                return vec.FV().NumPy().copy(), stats
            slow = len(stats.history) >= 2 and stats.history[-1] > self.CHORD_CONTRACTION * stats.history[-2]
            if inverse is None or self.newton == "full" or slow:
                self.form.AssembleLinearization(vec)
                inverse = self.form.mat.Inverse(self.freedofs, inverse="umfpack")
                stats.factorizations += 1
            self._update.data = inverse * self._residual
            vec.data -= self._update
            stats.iterations += 1
            du = self._update.FV().NumPy()
            if not np.all(np.isfinite(du)):
                stats.reason = "non-finite Newton update"
                return vec.FV().NumPy().copy(), stats
            size = float(np.max(np.abs(du[:n])))
            stats.history.append(size)
            if size <= self.newton_tol:
                stats.converged = True
                break
        else:
            stats.reason = f"Newton did not converge in {self.newton_max_iter} iterations (last |dC| {size:.2e})"
        return vec.FV().NumPy().copy(), stats

    def _guarded_solve(self, state: SolverState, dt: float) -> tuple[np.ndarray | None, NewtonStats]:
        """:meth:`solve`, with a failure of the linear algebra reported as a failed solve."""
        try:
            return self.solve(state, dt)
        except (RuntimeError, ArithmeticError, np.linalg.LinAlgError) as err:
            log.warning("solve failed at dt=%.3g: %s", dt, err)
            return None, NewtonStats(reason=f"solver error: {err}")

    def step(self, state: SolverState, dt: float) -> StepOutcome:
        """Advance by dt; error = max |C(dt) - C(shrink dt)| / max |C(dt)| over the vertices."""
        u_full, full = self._guarded_solve(state, dt)
        iterations, factorizations = full.iterations, full.factorizations
        if not full.converged or u_full is None:
            return StepOutcome(None, np.inf, False, iterations, factorizations, full.reason)
        u_short, short = self._guarded_solve(state, self.shrink * dt)
        iterations += short.iterations
        factorizations += short.factorizations
        if not short.converged or u_short is None:
            return StepOutcome(None, np.inf, False, iterations, factorizations, short.reason)
        C_full, C_short = self.problem.nodal_C(u_full), self.problem.nodal_C(u_short)
        scale = max(float(np.max(np.abs(C_full))), 1e-300)
        error = float(np.max(np.abs(C_full - C_short))) / scale
        keep = max(self.order - 1, 0)
        previous = ((state.t, state.u),) + state.previous[: keep - 1] if keep else ()
        new = SolverState(t=state.t + dt, u=u_full, previous=previous)
        return StepOutcome(new, error, True, iterations, factorizations)

    def fixed_step(self, state: SolverState, dt: float) -> StepOutcome:
        """Advance by dt with one solve and no error estimate (for order studies)."""
        u, stats = self.solve(state, dt)
        keep = max(self.order - 1, 0)
        previous = ((state.t, state.u),) + state.previous[: keep - 1] if keep else ()
        if not stats.converged:
            return StepOutcome(None, np.inf, False, stats.iterations, stats.factorizations, stats.reason)
        return StepOutcome(SolverState(state.t + dt, u, previous), 0.0, True, stats.iterations, stats.factorizations)


def linearization_check(
    problem: PhaseFieldProblem, form: ng.BilinearForm, u: np.ndarray, direction: np.ndarray, eps: float = 1e-6
) -> float:
    """Relative difference between the NGSolve Jacobian and a central finite difference of R(u).

    Used by the tests to verify NGSolve's automatic linearization.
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
