"""Variable-step BDF stepping with Newton on the NGSolve linearization.

``BDFStepper.step(state, dt)`` returns a :class:`StepOutcome` with the new state and an error
estimate; it never decides about acceptance (that is :mod:`electrovesicle.stepping.controller`'s job)
and knows nothing of output. A failed Newton solve is reported as ``converged = False``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from ..fem.core.problem import PhaseFieldProblem
from .bordered import BorderedJacobian, BorderedSystem
from .linear_solver import SOLVER_ERRORS, JacobianCache, RefreshPolicy, parallel_section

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
    order: int = 1  # order of the error estimate (the controller's exponent is 1 / (order + 1))

    @property
    def solve_failed(self) -> bool:
        """The Newton or linear solve failed (no usable error estimate), as opposed to an error-test rejection."""
        return not self.converged or not math.isfinite(self.error)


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
    """Variable-step BDF-1/2 with Newton and one of two error estimates.

    Error estimates (max over vertices of |C error| divided by max |C|):

    - ``"paper"`` (§5.1): solve with dt and with ``shrink * dt`` and compare (two solves per step);
    - ``"predictor"``: Milne's device, one solve per step: the polynomial predictor through the last
      ``order + 1`` accepted states gives ``err = dt / (t_new - t_oldest) * (C - C_predicted)``; the
      first step (no history) uses the paper's comparison.

    Args:
        problem: the discretized problem.
        order: BDF order (1 or 2).
        newton_tol: Newton stops when an update (max |delta C| and dp, gamma relative: ``problem.update_size``) is
            below this.
        newton_max_iter: iterations before the solve counts as failed.
        shrink: the comparison step of the paper estimate is ``shrink * dt`` (paper: 0.8).
        estimate: "paper" or "predictor".
        policy: when the Jacobian is refreshed (:class:`RefreshPolicy`; default chord Newton per solve).
        solver: NGSolve sparse direct solver ("umfpack", "pardiso" or the safeguarded PARDISO's type).
    """

    def __init__(
        self,
        problem: PhaseFieldProblem,
        order: int,
        newton_tol: float,
        newton_max_iter: int,
        shrink: float,
        estimate: str = "paper",
        policy: RefreshPolicy | None = None,
        solver: str = "umfpack",
    ) -> None:
        self.problem = problem
        self.order = order
        self.newton_tol = newton_tol
        self.newton_max_iter = newton_max_iter
        self.shrink = shrink
        self.estimate = estimate
        self.form = problem.residual_form()
        policy = policy or RefreshPolicy()
        if problem.bordered:  # the multipliers out of the element assembly (stepping/bordered.py)
            self.jacobian: JacobianCache = BorderedJacobian(BorderedSystem(problem), solver, policy)
        else:
            free = problem.free_dofs(problem.space)  # the upper half's under a mirror map
            self.jacobian = JacobianCache(self.form, free, solver, policy, extend=problem.mirrored_inverse)
        self._residual = problem.solution.vec.CreateVector()
        self._update = problem.solution.vec.CreateVector()
        self._trial: tuple[SolverState, float, np.ndarray] | None = None  # the last probe, reused by step
        self.predicted: np.ndarray = np.zeros(0)  # the predictor of the last solve (see _prepare)

    @property
    def kept_states(self) -> int:
        """Earlier accepted states a :class:`SolverState` must carry (BDF history plus predictor)."""
        return self.order if self.estimate == "predictor" else self.order - 1

    def _prepare(self, state: SolverState, dt: float) -> np.ndarray:
        """Set the BDF coefficients and history for a step of size dt; return the predictor.

        The predictor (the polynomial through the kept states) is Newton's initial guess and, for the
        ``"predictor"`` estimate, the value the solution is compared with: :meth:`solve` keeps it in
        ``self.predicted``.
        """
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
        return extrapolate(times, states, state.t + dt)

    def solve(self, state: SolverState, dt: float) -> tuple[np.ndarray, NewtonStats]:
        """One implicit step of size dt by Newton; the Jacobian is refreshed as the policy says."""
        p = self.problem
        guess = self.predicted = self._prepare(state, dt)
        rate = float(p.rate.Get())
        p.set_solution(guess)
        vec = p.solution.vec
        stats = NewtonStats()
        size = np.inf
        before = self.jacobian.factorizations
        with parallel_section():
            for k in range(self.newton_max_iter):
                self.jacobian.residual(vec, self._residual)
                res = self._residual.FV().NumPy()
                if not np.all(np.isfinite(res)):
                    stats.reason = "non-finite residual"
                    break
                if self.jacobian.needs_refresh(rate, stats.history, self.newton_tol, self.newton_max_iter - k):
                    self.jacobian.refresh(vec, rate)
                self._update.data = self.jacobian.inverse * self._residual
                vec.data -= self._update
                stats.iterations += 1
                du = self._update.FV().NumPy()
                if not np.all(np.isfinite(du)):
                    stats.reason = "non-finite Newton update"
                    break
                size = p.update_size(du, vec.FV().NumPy())
                stats.history.append(size)
                if self.jacobian.converged(stats.history, self.newton_tol):
                    stats.converged = True
                    break
            else:
                stats.reason = (
                    f"Newton did not converge in {self.newton_max_iter} iterations (last update {size:.2e}: "
                    "max |dC|, or dp or gamma relative to max(|value|, 1))"
                )
        stats.factorizations = self.jacobian.factorizations - before
        if not stats.converged:
            self.jacobian.invalidate()
        return vec.FV().NumPy().copy(), stats

    def _guarded_solve(self, state: SolverState, dt: float) -> tuple[np.ndarray | None, NewtonStats]:
        """:meth:`solve`, with a failure of the linear algebra reported as a failed solve."""
        try:
            return self.solve(state, dt)
        except SOLVER_ERRORS as err:
            log.warning("solve failed at dt=%.3g: %s", dt, err)
            self.jacobian.reset()
            return None, NewtonStats(reason=f"solver error: {err}")

    def trial_change(self, state: SolverState, dt: float) -> tuple[float | None, NewtonStats]:
        """Relative change max|C(dt) - C| / max|C(dt)| of one implicit solve from ``state`` (None if it failed).

        From a state without history this is an implicit Euler step; the initial-step choice probes with it.
        """
        u, stats = self._guarded_solve(state, dt)
        self._trial = None
        if u is None or not stats.converged:
            return None, stats
        self._trial = (state, dt, u)  # the first step is usually the last probe: step() reuses its solve
        return self._relative_max(u - state.u, u), stats

    def _advance(self, state: SolverState, dt: float, u: np.ndarray) -> SolverState:
        keep = self.kept_states
        previous = ((state.t, state.u),) + state.previous[: keep - 1] if keep else ()
        return SolverState(t=state.t + dt, u=u, previous=previous)

    def _relative_max(self, difference: np.ndarray, u: np.ndarray) -> float:
        scale = max(float(np.max(np.abs(self.problem.nodal_C(u)))), 1e-300)
        return float(np.max(np.abs(self.problem.nodal_C(difference)))) / scale

    def step(self, state: SolverState, dt: float) -> StepOutcome:
        """Advance by dt; the outcome carries the error estimate and the order it is of.

        A step from the state and of the size of the last :meth:`trial_change` reuses that probe's solve (the same
        implicit Euler step; its Newton iterations were counted with the probe).
        """
        trial, self._trial = self._trial, None
        u_full: np.ndarray | None
        if trial is not None and trial[0] is state and trial[1] == dt:
            u_full, full = trial[2].copy(), NewtonStats(converged=True)
        else:
            u_full, full = self._guarded_solve(state, dt)
        iterations, factorizations = full.iterations, full.factorizations
        if not full.converged or u_full is None:
            return StepOutcome(None, np.inf, False, iterations, factorizations, full.reason)
        if self.estimate == "predictor" and state.previous:
            # the predictor estimate keeps `order` earlier states, so Newton's guess is the predictor through
            # all of them (the last order + 1 accepted states)
            assert len(state.previous) <= self.order, "the predictor estimate keeps order earlier states"
            used = state.previous
            t_oldest = used[-1][0]
            error = dt / (state.t + dt - t_oldest) * self._relative_max(u_full - self.predicted, u_full)
            order = min(self.order, len(used))
            return StepOutcome(self._advance(state, dt, u_full), error, True, iterations, factorizations, order=order)
        u_short, short = self._guarded_solve(state, self.shrink * dt)
        iterations += short.iterations
        factorizations += short.factorizations
        if not short.converged or u_short is None:
            return StepOutcome(None, np.inf, False, iterations, factorizations, short.reason)
        error = self._relative_max(u_full - u_short, u_full)
        order = min(self.order, len(state.previous) + 1)
        return StepOutcome(self._advance(state, dt, u_full), error, True, iterations, factorizations, order=order)


def extrapolate(times: list[float], states: list[np.ndarray], t: float) -> np.ndarray:
    """Lagrange polynomial through (times[i], states[i]) evaluated at t (a copy of states[0] if one point)."""
    out = np.zeros_like(states[0])
    for i, (ti, ui) in enumerate(zip(times, states, strict=True)):
        weight = 1.0
        for j, tj in enumerate(times):
            if j != i:
                weight *= (t - tj) / (ti - tj)
        out += weight * ui
    return out
