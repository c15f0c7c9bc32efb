"""Newton solves with the bordered Jacobian [[A, B], [R^T, D]] of :mod:`electrovesicle.fem.bordered`.

A is factored as the full matrix was (:class:`~electrovesicle.stepping.linear_solver.JacobianCache`); at each
refresh Y = A^-1 B (two solves) and the 2 x 2 Schur complement S = D - R^T Y are formed, and every Newton
update is y0 = A^-1 r_x, dm = S^-1 (r_m - R^T y0), dx = y0 - Y dm: block elimination, exact in exact arithmetic
(tests/test_bordered.py compares it with the full matrix's solve).
"""

from __future__ import annotations

from typing import Any

import ngsolve as ng
import numpy as np

from ..fem.bordered import BorderedSystem
from .linear_solver import JacobianCache, RefreshPolicy

__all__ = ["BorderedInverse", "BorderedJacobian"]


class BorderedInverse(ng.BaseMatrix):
    """The inverse of the bordered Jacobian as an NGSolve operator on full residual vectors."""

    def __init__(self, system: BorderedSystem, inner: Any, Y: np.ndarray, R: np.ndarray, schur: np.ndarray) -> None:
        super().__init__()
        self.system, self.inner, self.Y, self.R, self.schur = system, inner, Y, R, schur
        self._x = system.state.vec.CreateVector()
        self._y = system.state.vec.CreateVector()
        self.size = system.problem.space.ndof

    def Height(self) -> int:  # noqa: N802 (NGSolve's interface)
        return self.size

    def Width(self) -> int:  # noqa: N802
        return self.size

    def Mult(self, x: ng.BaseVector, y: ng.BaseVector) -> None:  # noqa: N802
        s = self.system
        full = x.FV().NumPy()
        self._x.FV().NumPy()[:] = full[s.reduced]
        self._y.data = self.inner * self._x
        y0 = self._y.FV().NumPy()
        dm = np.linalg.solve(self.schur, full[s.multipliers] - self.R @ y0)
        out = y.FV().NumPy()
        out[:] = 0.0
        out[s.reduced] = y0 - self.Y @ dm
        out[s.multipliers] = dm


class BorderedJacobian(JacobianCache):
    """:class:`JacobianCache` of the bordered Jacobian: A is assembled and factored, the borders added on top.

    Args:
        system: the problem's :class:`BorderedSystem`.
        solver: NGSolve inverse type for A.
        policy: refresh rules.
    """

    def __init__(self, system: BorderedSystem, solver: str, policy: RefreshPolicy) -> None:
        super().__init__(system.form, system.freedofs, solver, policy)
        self.system = system
        self._free = np.array(system.freedofs, dtype=bool)

    def residual(self, vec: ng.BaseVector, out: ng.BaseVector) -> None:
        """The full residual at ``vec`` from the pieces of the bordered system (:meth:`BorderedSystem.apply`)."""
        self.system.apply(vec, out)

    def linearize(self, vec: ng.BaseVector) -> ng.BaseMatrix:
        """A at the reduced state ``vec`` (:meth:`BorderedSystem.linearize`)."""
        return self.system.linearize(vec)

    def refresh(self, vec: ng.BaseVector, rate: float) -> None:
        """Assemble and factor A at the full state ``vec``; form Y = A^-1 B and the Schur complement."""
        s = self.system
        s.set_state(vec.FV().NumPy())
        super().refresh(s.state.vec, rate)
        inner = self.inverse
        self.inverse = None
        B, R, D = s.borders()
        B[~self._free] = 0.0
        R[:, ~self._free] = 0.0
        Y = np.zeros_like(B)
        column, solved = s.state.vec.CreateVector(), s.state.vec.CreateVector()
        for j in range(B.shape[1]):
            column.FV().NumPy()[:] = B[:, j]
            solved.data = inner * column
            Y[:, j] = solved.FV().NumPy()
        self.inverse = s.problem.mirrored_inverse(BorderedInverse(s, inner, Y, R, D - R @ Y))
