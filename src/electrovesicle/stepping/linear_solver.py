"""Sparse direct factorizations of the Newton matrix, and when to refresh them.

The Jacobian of one implicit step is ``rate * M + K(u)`` (M the C mass term, K the linearized
static rows). :class:`JacobianCache` assembles and factors it on demand and says whether a kept
factorization may serve the next iteration: the stepper asks ``needs_refresh`` and reports each
iteration's contraction. Knows nothing of time-step control.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import ngsolve as ng
import numpy as np
from netgen.meshing import NgException

from ..model.parameters import ConfigError

__all__ = [
    "CONTRACTION_MEMORY",
    "SOLVER_ERRORS",
    "JacobianCache",
    "RefreshPolicy",
    "SingularMatrixError",
    "available_solvers",
    "contraction_estimate",
    "parallel_section",
    "resolve_solver",
    "saddle_point_solver",
    "threads",
]

log = logging.getLogger(__name__)


THREADS_ENV = "ELECTROVESICLE_THREADS"


def threads() -> int:
    """Threads for NGSolve's assembly (env ``ELECTROVESICLE_THREADS``; default 1).

    One thread by default: threaded assembly sums element contributions in a varying order, so results
    differ between runs at round-off (bitwise reproducibility is lost), and on the shared 2-core machine
    two threads were slower (docs/performance.md).
    """
    value = os.environ.get(THREADS_ENV, "")
    return max(1, int(value)) if value.strip().isdigit() else 1


@contextlib.contextmanager
def parallel_section() -> Iterator[None]:
    """NGSolve's TaskManager with :func:`threads` threads (a no-op for one thread)."""
    n = threads()
    if n == 1:
        yield
        return
    ng.SetNumThreads(n)
    with ng.TaskManager():
        yield


class SingularMatrixError(ArithmeticError):
    """The Newton matrix could not be factored without perturbing pivots, even with PARDISO's safeguards."""


SOLVER_ERRORS: tuple[type[BaseException], ...] = (
    RuntimeError,
    ArithmeticError,
    np.linalg.LinAlgError,
    NgException,  # e.g. "UmfpackInverse: Numeric factorization failed" for a singular matrix
)
"""Exceptions of the linear algebra that a stepper reports as a failed solve (a rejection), not a crash."""

PARDISO_TYPE = "electrovesicle_pardiso"
"""NGSolve inverse type registered by :func:`_register_pardiso` (MKL PARDISO without iterative refinement)."""
PARDISO_SAFE_TYPE = "electrovesicle_pardiso_safe"
"""The same with scaling, weighted matching and iterative refinement on: the fallback after perturbed pivots."""
SAFE_REFINEMENT_STEPS = 4
"""Iterative refinement steps of the safeguarded factorization (MKL ``iparm[7]``)."""


@functools.cache
def _register_pardiso() -> bool:
    """Register :data:`PARDISO_TYPE`: NGSolve's MKL PARDISO wrapper with iterative refinement off.

    Also switches off scaling and weighted matching (``iparm[10]``, ``iparm[12]``), see ``_call_pardiso``.

    NGSolve 6.2 sets ``iparm[7] = 16`` (up to 16 refinement steps per solve, after the caller's ``params``,
    so they cannot override it). On the 26k-DOF Case I Jacobian each solve then costs 0.040 s instead of
    0.0042 s, for the same relative residual (1.3e-14 vs 1.1e-14, docs/performance.md). Newton corrects any
    linear-solve inaccuracy anyway, since every residual is assembled exactly.
    """
    try:
        from ngsolve.solvers.mkl_pardiso import MKLPardiso
    except ImportError:  # pragma: no cover - NGSolve without the PARDISO wrapper
        return False

    class _Pardiso(MKLPardiso):  # type: ignore[misc]
        safeguards = False
        perturbed_pivots = 0

        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self._params[7] = SAFE_REFINEMENT_STEPS if self.safeguards else 0  # max iterative refinement steps

        def _call_pardiso(self, phase: int) -> None:
            # Without safeguards: no scaling and no weighted matching (NGSolve's Analyze sets iparm[12] = 1 for
            # unsymmetric matrices just before it calls PARDISO, so they are switched off here): the symbolic
            # analysis then depends on the sparsity pattern only, and a kept analysis and a fresh one factor the
            # same matrix bit for bit (resume). Measured in docs/performance.md on a fig6 Jacobian:
            # analysis and factorization 0.41-0.48 -> 0.23-0.25 s, refactorization 0.079 -> 0.055 s, relative
            # residual 4.1e-15 (5.6e-14 before). The price is that a zero pivot is perturbed instead of
            # permuted away; iparm[13] counts those, and JacobianCache falls back to the safeguarded type.
            self._params[10] = 1 if self.safeguards else 0
            self._params[12] = 1 if self.safeguards else 0
            super()._call_pardiso(phase)
            if phase in (12, 22):  # analysis + factorization, factorization
                self.perturbed_pivots = int(self._params[13])

    class _SafePardiso(_Pardiso):
        safeguards = True

    ng.la.RegisterInverseType(PARDISO_TYPE, _Pardiso)
    ng.la.RegisterInverseType(PARDISO_SAFE_TYPE, _SafePardiso)
    return True


@functools.cache
def _pardiso_works() -> bool:
    """True if NGSolve can load MKL's PARDISO (the ``mkl`` wheel); probed once on a 1x1 system."""
    from ngsolve.meshes import MakeStructured2DMesh

    if not _register_pardiso():
        return False
    mesh = MakeStructured2DMesh(nx=1, ny=1)
    space = ng.H1(mesh, order=1)
    u, v = space.TnT()
    form = ng.BilinearForm(u * v * ng.dx).Assemble()
    try:
        form.mat.Inverse(space.FreeDofs(), inverse=PARDISO_TYPE)
    except Exception as err:  # NGSolve raises a plain Exception when MKL is missing
        log.debug("pardiso unavailable: %s", err)
        return False
    return True


def available_solvers() -> list[str]:
    """Sparse direct solvers usable here, fastest first."""
    return (["pardiso"] if _pardiso_works() else []) + ["umfpack"]


def saddle_point_solver() -> str:
    """The inverse type of the Stokes model's coupled Newton matrix: PARDISO with its safeguards, else UMFPACK.

    The zero pressure block defeats the fast PARDISO's pattern-only ordering (it perturbs a pivot on every
    factorization, so the safeguarded one would follow each time). UMFPACK's numerical pivoting fills in more as
    the step grows: on the Taylor drop (b = 1 um) its linearization and factorization took 3.2 s at the first step
    and 16-17 s at the last, against 3.5-5.0 s throughout for the safeguarded PARDISO's factorization
    (docs/decisions.md#stokes-solver).
    """
    return PARDISO_SAFE_TYPE if _pardiso_works() else "umfpack"


def resolve_solver(name: str) -> str:
    """Map a ``time.linear_solver`` value to an NGSolve inverse type.

    Raises:
        ConfigError: pardiso was asked for explicitly and MKL is not installed (one line, exit 2 on the CLI).
    """
    if name == "auto":
        return available_solvers()[0]
    if name == "pardiso" and not _pardiso_works():
        raise ConfigError("time.linear_solver = 'pardiso' needs MKL: pip install mkl (or use 'auto' / 'umfpack')")
    return name


@dataclass
class RefreshPolicy:
    """When a kept factorization must be replaced.

    Attributes:
        every_iteration: fresh Jacobian at every Newton iteration (the reference path).
        per_solve: a new factorization at the start of every implicit solve (chord Newton).
        contraction: refresh when an iteration reduces the update by less than this factor.
        rate_change: refresh when the BDF rate differs from the factored one by more than this (relative).
    """

    every_iteration: bool = False
    per_solve: bool = True
    contraction: float = 0.3
    rate_change: float = 0.5


CONTRACTION_MEMORY = 0.3
"""How much of the previous contraction estimate a Newton solve keeps per iteration (CVODE's CRDOWN)."""


def contraction_estimate(history: list[float]) -> float:
    """Newton's contraction rate from its update sizes (at least two): rho_k = max(0.3 rho_(k-1), |d_k| / |d_(k-1)|).

    The last ratio alone can be small by chance while the iteration has not settled: with the
    leak-free densities' nearly undetermined multipliers the updates 1, 0.34, 5.6e-3 were followed by 4.9e-3, and
    the solve had stopped 0.5 % short in dp and gamma (docs/decisions.md#numerics).
    """
    rho = history[1] / max(history[0], 1e-300)
    for previous, current in zip(history[1:-1], history[2:], strict=True):
        rho = max(CONTRACTION_MEMORY * rho, current / max(previous, 1e-300))
    return rho


class JacobianCache:
    """Assemble, factor and keep the Newton matrix of a residual form.

    Args:
        form: the residual form (its ``AssembleLinearization`` gives the Jacobian).
        freedofs: free degrees of freedom.
        solver: NGSolve inverse type ("umfpack", "pardiso", or :data:`PARDISO_SAFE_TYPE` alone).
        policy: refresh rules.
        extend: wraps each factorization (e.g. a mirror map's extension of its updates to the lower half,
            fem/terms/mirror.py); None keeps it as it is.
    """

    def __init__(
        self,
        form: ng.BilinearForm,
        freedofs: Any,
        solver: str,
        policy: RefreshPolicy,
        extend: Callable[[Any], Any] | None = None,
    ) -> None:
        self.form = form
        self.freedofs = freedofs
        self.extend = extend
        self.solver = solver
        self.policy = policy
        self.inverse: Any = None
        self.factored_rate = 0.0
        self.factorizations = 0
        self.safeguarded_factorizations = 0  # PARDISO refactored with its safeguards after perturbed pivots
        self._factorization: Any = None  # kept PARDISO object: its symbolic analysis serves later refreshes

    def residual(self, vec: ng.BaseVector, out: ng.BaseVector) -> None:
        """The residual whose Jacobian this is, at ``vec``, into ``out``."""
        self.form.Apply(vec, out)

    def linearize(self, vec: ng.BaseVector) -> ng.BaseMatrix:
        """The Jacobian at ``vec``, assembled into the matrix that stays the same object from refresh to refresh
        (a kept PARDISO factorization refactors it in place)."""
        self.form.AssembleLinearization(vec)
        return self.form.mat

    def invalidate(self) -> None:
        """Drop the kept factorization (e.g. after a failed solve); PARDISO keeps its symbolic analysis."""
        self.inverse = None

    def reset(self) -> None:
        """Drop the factorization and its analysis, so the next refresh starts as a fresh run would."""
        self.inverse = None
        self._factorization = None

    def needs_refresh(self, rate: float, history: list[float], tol: float, remaining: int) -> bool:
        """Whether to assemble and factor before this Newton iteration.

        Args:
            rate: current BDF coefficient of C (1/time).
            history: sizes of the solve's earlier updates (max |delta C| and the relative update of dp and gamma;
                empty at its first iteration).
            tol: the Newton tolerance.
            remaining: iterations left in this solve, this one included.
        """
        p = self.policy
        if self.inverse is None or p.every_iteration or (p.per_solve and not history):
            return True
        if abs(rate - self.factored_rate) > p.rate_change * abs(self.factored_rate):
            return True
        if len(history) < 2:
            return False
        contraction = history[-1] / max(history[-2], 1e-300)
        if contraction > p.contraction:
            return True
        # at this contraction, would the remaining iterations reach the tolerance?
        return history[-1] * contraction**remaining > tol

    def converged(self, history: list[float], tol: float) -> bool:
        """Newton stopping test: the last update, or (chord iterations) the estimated remaining error.

        With contraction rho < 1 the distance to the solution after the last update is about
        |delta| rho / (1 - rho) (the standard estimate of modified Newton codes); the reference path
        (``every_iteration``) uses the plain test |delta| <= tol. rho is :func:`contraction_estimate`, which
        remembers a slower earlier contraction: one lucky ratio does not end the solve.
        """
        if history[-1] <= tol:
            return True
        if self.policy.every_iteration or len(history) < 2:
            return False
        rho = contraction_estimate(history)
        return rho < 1.0 and history[-1] * rho / (1.0 - rho) <= tol

    def refresh(self, vec: ng.BaseVector, rate: float) -> None:
        """Assemble the Jacobian at ``vec`` and factor it.

        With PARDISO a kept factorization object is refactored in place (numerical phase only: the
        sparsity pattern of the Jacobian never changes), 0.05-0.1 s instead of 0.34 s on the paper mesh.
        UMFPACK (the reference path) factors from scratch every time.

        A PARDISO factorization that perturbed pivots (a zero pivot the pattern-only ordering could not avoid;
        its solves are then inaccurate) is replaced by a fresh one with scaling, weighted matching and
        iterative refinement on, for this Jacobian only: the kept fast analysis still serves the next refresh,
        so whether the fallback is taken depends on the matrix alone (resume stays bitwise).

        Raises:
            SingularMatrixError: the safeguarded factorization perturbed pivots (singular matrix).
            NgException: UMFPACK could not factor the matrix.
        """
        self.inverse = None
        matrix = self.linearize(vec)
        if self.solver != "pardiso":
            inverse = matrix.Inverse(self.freedofs, inverse=self.solver)
            if getattr(inverse, "perturbed_pivots", 0):  # the safeguarded PARDISO chosen directly (Stokes)
                raise SingularMatrixError(f"singular Newton matrix: {inverse.perturbed_pivots} perturbed pivots")
        else:
            if self._factorization is not None:
                self._factorization.Update()
            else:
                self._factorization = matrix.Inverse(self.freedofs, inverse=PARDISO_TYPE)
            inverse = self._factorization
            if inverse.perturbed_pivots:
                log.debug("PARDISO perturbed %d pivots; refactoring with safeguards", inverse.perturbed_pivots)
                inverse = matrix.Inverse(self.freedofs, inverse=PARDISO_SAFE_TYPE)
                self.safeguarded_factorizations += 1
                if inverse.perturbed_pivots:
                    raise SingularMatrixError(
                        f"singular Newton matrix: {inverse.perturbed_pivots} perturbed pivots with PARDISO's "
                        "scaling and matching on"
                    )
        self.inverse = inverse if self.extend is None else self.extend(inverse)
        self.factored_rate = rate
        self.factorizations += 1
