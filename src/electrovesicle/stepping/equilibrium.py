"""Direct equilibrium of the gradient flow: Newton on the stationary residual (docs/model.md#direct-equilibria).

At a steady state dC/dt = 0, so the state solves R(u) = 0 with the BDF rate and history set to zero; the
multipliers dp and gamma keep their constraint rows. In the "maxwell" model the traction is lagged exactly as in
the flow (refreshed from the current state), so an outer fixed-point loop alternates "traction from u" and
"Newton for u at that traction" until the shape stops changing (an axial shift aside). The result is the fixed
point the flow relaxes to (if it is stable, which this solve does not check), found in a few linear solves instead
of thousands of steps. The Newton matrix is the stepper's (bordered on the adaptive mesh, the configured sparse
solver), kept across iterations and traction updates while it contracts well (chord Newton).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import ngsolve as ng
import numpy as np

from ..fem.core.problem import PhaseFieldProblem
from .bordered import BorderedJacobian, BorderedSystem
from .linear_solver import SOLVER_ERRORS, JacobianCache, RefreshPolicy, parallel_section, resolve_solver

__all__ = ["Equilibrium", "solve_equilibrium", "stationary_jacobian"]

log = logging.getLogger(__name__)
CONTRACTION = 0.3
"""Refresh the kept factorization when a Newton iteration shrinks the update by less than this factor."""
PSEUDO_START = 10.0
"""First pseudo time step, in units of time.dt_max, after a failed Newton solve (10 converged where 100 did not)."""
PSEUDO_END = 1e4
"""Pseudo time steps beyond this (in time.dt_max) give way to plain Newton."""
DIVERGENCE = 10.0
"""A Newton solve whose update grows to this multiple of its first has failed (stop iterating)."""


@dataclass(frozen=True)
class Equilibrium:
    u: np.ndarray
    converged: bool
    outer_iterations: int
    newton_iterations: int
    change: float  # max |C| change of the last outer iteration
    factorizations: int = 0
    pseudo_time: bool = False  # whether the solve went through pseudo time steps


def stationary_jacobian(problem: PhaseFieldProblem) -> JacobianCache:
    """The flow's Newton matrix at rate 0, factored as the stepper factors it, and kept across iterations.

    Bordered on the adaptive mesh (the multipliers out of the element assembly, stepping/bordered.py), with the
    configured sparse solver (PARDISO where available); refreshed only when an iteration contracts by less than
    :data:`CONTRACTION` (chord Newton), so one factorization serves several traction updates.
    """
    solver = resolve_solver(problem.config.time.linear_solver)
    policy = RefreshPolicy(per_solve=False, contraction=CONTRACTION)
    if problem.bordered:
        return BorderedJacobian(BorderedSystem(problem), solver, policy)
    free = problem.free_dofs(problem.space)  # the upper half's under a mirror map
    return JacobianCache(problem.residual_form(), free, solver, policy, extend=problem.mirrored_inverse)


def _axial_shift(problem: PhaseFieldProblem, u: np.ndarray) -> ng.BaseVector:
    """The state's rigid axial shift direction: dC/dz in the C dofs (free dofs only), zero elsewhere."""
    problem.set_solution(u)
    shift = ng.GridFunction(problem.space)
    problem.state_layout.component(shift, "C").Set(ng.grad(problem.field("C"))[1])
    values = shift.vec.FV().NumPy()
    values[~np.array(problem.space.FreeDofs(), dtype=bool)] = 0.0
    others = np.ones(len(values), dtype=bool)
    others[problem.state_layout.range("C")] = False
    values[others] = 0.0
    return shift.vec


def _newton(
    problem: PhaseFieldProblem,
    jacobian: JacobianCache,
    u: np.ndarray,
    tol: float,
    max_iter: int,
    rate: float = 0.0,
    hold: bool = False,
) -> tuple[np.ndarray, int, bool]:
    """Newton, with ``hold`` the axial shift held out: each update then solves the bordered system
    [[J, t], [t^T, 0]] (delta, lambda) = (r, 0), t the shift direction at u, from J's factorization.

    ``rate`` 0 is the stationary residual; rate > 0 one implicit Euler step of pseudo time 1/rate from u.
    Between distant electrodes J is almost singular along t (the vesicle's free translation), and any net axial
    force, physical or of the discretization, moves a plain Newton step along it: on the adaptive Cell mesh with a
    free area the field-free solve took 16 iterations and 8 factorizations with jumps of max |delta C| up to
    6.5e-2 (held out: 6 iterations, 3 factorizations), and the traction loop slid the vesicle 1.1 nm per update.
    Held out, the iteration converges to the state where everything but a net axial force lambda t balances.
    """
    shift = _axial_shift(problem, u) if hold and problem.mirror is None else None  # no shift in the symmetric space
    problem.rate.Set(rate)
    problem.history.vec.FV().NumPy()[:] = -rate * problem.state_layout.view(u, "C")
    problem.set_solution(u)
    vec = problem.solution.vec
    residual, update, response = vec.CreateVector(), vec.CreateVector(), vec.CreateVector()
    history: list[float] = []
    factored, projection = -1, 1.0
    with parallel_section():
        for iteration in range(1, max_iter + 1):
            jacobian.residual(vec, residual)
            try:
                if jacobian.needs_refresh(rate, history, tol, max_iter - iteration + 1):
                    jacobian.refresh(vec, rate)
                update.data = jacobian.inverse * residual
                if shift is not None:
                    if jacobian.factorizations != factored:  # J^-1 t, once per factorization
                        response.data = jacobian.inverse * shift
                        factored, projection = jacobian.factorizations, ng.InnerProduct(shift, response)
                    update.data -= (ng.InnerProduct(shift, update) / projection) * response
            except SOLVER_ERRORS as err:
                log.warning("equilibrium: linear solve failed: %s", err)
                jacobian.reset()
                return problem.get_solution(), iteration, False
            vec.data -= update
            step = problem.update_size(update.FV().NumPy(), vec.FV().NumPy())
            if not np.isfinite(step):
                jacobian.invalidate()
                return problem.get_solution(), iteration, False
            history.append(step)
            if jacobian.converged(history, tol):
                return problem.get_solution(), iteration, True
            if step > DIVERGENCE * history[0]:
                break
    jacobian.invalidate()
    log.debug("equilibrium: Newton failed, updates %s", " ".join(f"{size:.2e}" for size in history))
    return problem.get_solution(), max_iter, False


def shape_change(problem: PhaseFieldProblem, old: np.ndarray, new: np.ndarray) -> float:
    """max |C_new - C_old| at the vertices, less the best-fitting rigid axial shift -dz dC/dz of the old state.

    A vesicle between distant electrodes has an almost free axial translation, and a net force of the order of
    the discretization error (validation.md#frequency-scans) moves it by a nanometre or so at each traction update
    without changing its shape; that drift is not part of the shape the loop converges.
    """
    dC = problem.nodal_C(new) - problem.nodal_C(old)
    problem.set_solution(old)
    vertices = np.array([v.point for v in problem.mesh.vertices])
    points = problem.mesh(vertices[:, 0].copy(), vertices[:, 1].copy())
    dz = np.asarray(ng.grad(problem.field("C"))(points)).reshape(-1, 2)[:, 1]
    shift = float(dz @ dC) / max(float(dz @ dz), 1e-300)
    return float(np.max(np.abs(dC - shift * dz)))


def solve_equilibrium(
    problem: PhaseFieldProblem,
    u0: np.ndarray,
    tol: float = 1e-10,
    outer_tol: float = 1e-4,
    max_outer: int = 40,
    max_newton: int = 20,
    pseudo_first: bool = False,
) -> Equilibrium:
    """Stationary state near u0 (solver units), with the Maxwell traction iterated to self-consistency.

    Each outer iteration updates the traction and solves by Newton. When a Newton solve fails (the state is
    outside its basin: on the resolved adaptive mesh the tanh profile is too steep for one linear step to cross
    a deformation of a few percent), the loop holds the axial shift out (:func:`_newton`) and continues by
    implicit Euler steps of a pseudo time dtau from
    :data:`PSEUDO_START` time.dt_max, four times longer after each converged step and four times shorter after a
    failed one, and returns to plain Newton once a step changes the shape by less than ``outer_tol`` or dtau passes
    :data:`PSEUDO_END` time.dt_max; it stops only after a plain Newton update (rate 0) has changed the shape by
    less than ``outer_tol``, so the result is a stationary state.

    Args:
        problem: the discretized problem (its target area and volume already set, e.g. by ``initial_state``).
        u0: starting state.
        tol: Newton tolerance on max |delta C|.
        outer_tol: stop the traction loop when max |C| changes by less than this, an axial shift aside
            (:func:`shape_change`).
        max_outer, max_newton: iteration limits.
        pseudo_first: begin with the pseudo time steps instead of a plain Newton solve (a continuation whose
            previous solve needed them: its plain Newton would most likely fail again, at up to ``max_newton``
            iterations).
    """
    u, newton_total, change = u0.copy(), 0, np.inf
    jacobian = stationary_jacobian(problem)
    coupling = problem.maxwell
    dt_max = problem.nd.dt_max
    dtau, held = (PSEUDO_START * dt_max, True) if pseudo_first else (np.inf, False)
    pseudo = pseudo_first
    for outer in range(1, max_outer + 1):
        if coupling is not None:
            coupling.update(u)
        rate = 0.0 if np.isinf(dtau) else 1.0 / dtau
        new, iterations, ok = _newton(problem, jacobian, u, tol, max_newton, rate, hold=held)
        newton_total += iterations
        if not ok:
            dtau = PSEUDO_START * dt_max if np.isinf(dtau) else dtau / 4.0
            held = pseudo = True
            log.info("equilibrium: Newton failed in outer iteration %d; pseudo time step %.3g", outer, dtau)
            if dtau < problem.nd.dt_min:
                break
            continue
        change = shape_change(problem, u, new)
        u = new
        log.info(
            "equilibrium: outer %d, %d Newton iterations, rate %.3g, max |dC| %.2e", outer, iterations, rate, change
        )
        if rate == 0.0 and (coupling is None or change < outer_tol):
            return Equilibrium(u, True, outer, newton_total, change, jacobian.factorizations, pseudo)
        if not np.isinf(dtau):  # the shape has settled, or the step may grow
            dtau = np.inf if change < outer_tol or 4.0 * dtau > PSEUDO_END * dt_max else 4.0 * dtau
    log.warning("equilibrium: not converged after %d outer iterations (last max |dC| %.2e)", outer, change)
    return Equilibrium(u, False, outer, newton_total, change, jacobian.factorizations, pseudo)
