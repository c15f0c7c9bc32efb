"""Nondimensionalization: the one place where SI quantities become solver numbers and back.

Scales: length ``ell`` = 1 um, energy = the bending stiffness ``k`` (J), time
``tau = ell**3 / (M k)`` with the gradient-flow mobility ``M`` (m^3/(J s)). In these units
the gradient flow dC/dt = -M dF/dC reads dC/dt' = -dF'/dC with k' = 1.
"""

from __future__ import annotations

from dataclasses import dataclass

from .parameters import Config

__all__ = ["Scales", "Dimensionless"]

MICROMETRE = 1.0e-6


@dataclass(frozen=True)
class Scales:
    """Unit conversions between SI and solver units."""

    length: float  # m
    energy: float  # J
    time: float  # s

    @classmethod
    def from_config(cls, config: Config) -> Scales:
        k = config.membrane.k
        return cls(
            length=MICROMETRE,
            energy=k,
            time=MICROMETRE**3 / (config.phase_field.mobility * k),
        )

    @property
    def area(self) -> float:
        return self.length**2

    @property
    def volume(self) -> float:
        return self.length**3

    @property
    def pressure(self) -> float:
        """Pa per solver pressure unit (k / ell^3)."""
        return self.energy / self.length**3

    @property
    def tension(self) -> float:
        """N/m per solver tension unit (k / ell^2)."""
        return self.energy / self.length**2


@dataclass(frozen=True)
class Dimensionless:
    """Solver-unit numbers derived from a :class:`Config` (k = 1)."""

    R0: float
    half_width: float
    half_height: float
    b: float
    h: float
    c0: float
    z0: float
    c1: float
    dt0: float
    dt_min: float
    dt_max: float
    t_end: float
    equilibrium_tol: float

    @classmethod
    def from_config(cls, config: Config, scales: Scales | None = None) -> Dimensionless:
        s = scales or Scales.from_config(config)
        g, t = config.geometry, config.time
        return cls(
            R0=g.R0 / s.length,
            half_width=g.W / 2 / s.length,
            half_height=g.L / 2 / s.length,
            b=config.phase_field.b / s.length,
            h=config.mesh.h / s.length,
            c0=config.membrane.c0 * s.length,
            z0=config.initial.z0 / s.length,
            c1=config.constraints.c1 / s.pressure,
            dt0=t.dt0 / s.time,
            dt_min=t.dt_min / s.time,
            dt_max=t.dt_max / s.time,
            t_end=t.t_end / s.time,
            equilibrium_tol=t.equilibrium_tol * s.time,
        )
