"""The field terms of the gradient flow at fixed phi (paper eqs 20, 23, 24, 32-33), derived in docs/model.md §10.

With W the mixed variable (the paper's P = alpha_3 lap C + beta_3 . grad C + gamma_3) and s = grad phi . grad C,
the bending and flexoelectric densities combine to

    e_bm + e_fm = sqrt2/(3bk) (W^2 - kappa^2 b^2 s^2) - (kappa c0 / sqrt2)(1 - C^2) s,   kappa = 3 e11 d / (2 sqrt2),

so the discrete flow stays the exact gradient of the discrete energy at fixed phi: its C row is the partial
derivative of this density (with e_dm, e_de) at fixed W, plus the adjoint of the P row's dependence on C. NGSolve
differentiates the densities (``CoefficientFunction.Diff``); the adjoint of the field part of the P row is the
one explicit term -(e11 d / k) W grad phi . grad v. Solver units (k = 1).
"""

from __future__ import annotations

import math
from typing import Any

from . import electric_forms as ef
from .scaling import Dimensionless

__all__ = ["ElectricTerms"]

CF = Any
SQRT2 = math.sqrt(2.0)


class ElectricTerms:
    """Integrands added to the field-free residual when E0 > 0.

    Args:
        nd: dimensionless parameters (solver units, k = 1).
    """

    def __init__(self, nd: Dimensionless) -> None:
        self.nd = nd
        self.kappa = 3.0 * nd.e11 * nd.d0 / (2.0 * SQRT2)

    def flexo_shift(self, grad_C: CF, grad_phi: CF) -> CF:
        """beta_3 . grad C = -kappa b grad phi . grad C (eq 33), the field part of W."""
        return -self.kappa * self.nd.b * (grad_phi * grad_C)

    def static_density(self, C: CF, grad_C: CF, grad_phi: CF) -> CF:
        """The field-dependent part of the energy density at fixed W (see module docstring)."""
        nd, kappa = self.nd, self.kappa
        s = grad_phi * grad_C
        flexo = -SQRT2 / (3.0 * nd.b) * (kappa * nd.b * s) ** 2 - kappa * nd.c0 / SQRT2 * (1.0 - C * C) * s
        dm = ef.membrane_dielectric_density(grad_C, grad_phi, nd.d0, nd.b, nd.eps_m)
        de = ef.electrolyte_dielectric_density(C, grad_phi, nd.eps_i, nd.eps_o)
        return flexo + dm + de

    def c_row(self, C: CF, W: CF, grad_phi: CF, v: CF, grad_v: CF) -> CF:
        """Field part of the C row: d(static density)/dC [v] - (e11 d) W grad phi . grad v (eq 33's F_1, F_2)."""
        from ngsolve import grad

        density = self.static_density(C, grad(C), grad_phi)
        adjoint = -self.nd.e11 * self.nd.d0 * W * (grad_phi * grad_v)
        return density.Diff(C, v) + adjoint

    def p_row(self, grad_C: CF, grad_phi: CF, q: CF) -> CF:
        """Field part of the P row: -(beta_3 . grad C) q."""
        return -self.flexo_shift(grad_C, grad_phi) * q

    def phi_row(self, C: CF, grad_phi: CF, grad_w: CF) -> CF:
        """Conduction, eq (34) with eq (36)."""
        nd = self.nd
        return ef.conduction_equation(C, grad_phi, grad_w, nd.sigma_i, nd.sigma_m, 1.0)

    def energies(self, C: CF, W: CF, grad_C: CF, grad_phi: CF) -> dict[str, CF]:
        """Densities of F_bm (eq 19), F_fm (eq 20), F_dm (eq 23), F_de (eq 24) in terms of W."""
        nd, kappa = self.nd, self.kappa
        s = grad_phi * grad_C
        shifted = W + kappa * nd.b * s  # = (3 sqrt2 k / 4) g, g the bracket of eq (19)
        return {
            "bending": SQRT2 / (3.0 * nd.b) * shifted * shifted,
            "flexoelectric": -2.0 * SQRT2 / 3.0 * kappa * s * shifted - kappa * nd.c0 / SQRT2 * (1.0 - C * C) * s,
            "membrane_dielectric": ef.membrane_dielectric_density(grad_C, grad_phi, nd.d0, nd.b, nd.eps_m),
            "electrolyte_dielectric": ef.electrolyte_dielectric_density(C, grad_phi, nd.eps_i, nd.eps_o),
        }
