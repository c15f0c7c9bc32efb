"""The run-control sections of a configuration: time stepping (``[time]``) and what the run folder receives
(``[output]``); typed, frozen and in SI like :mod:`electrovesicle.model.parameters`, which gathers them into
:class:`~electrovesicle.model.parameters.Config`."""

from __future__ import annotations

from dataclasses import dataclass

from .declare import AUTO, Section, param

__all__ = ["GRADIENT_TIME_DEFAULTS", "MAX_STEP_GROWTH", "Output", "STOKES_TIME_FACTORS", "TimeControl"]

MAX_STEP_GROWTH = 2.414
"""Largest step growth factor: variable-step BDF2 is zero-stable only for step ratios below 1 + sqrt(2)
(Grigorieff 1983; Hairer, Norsett & Wanner, Solving ODEs I, III.5)."""


GRADIENT_TIME_DEFAULTS = {
    "dt_min": 1.0e-8,
    "dt_max": 100.0,
    "t_end": 2.0e4,
    "equilibrium_tol": 1.0e-7,
    "shape_rate_tol": 1.0e-7,
    "drift_rate_tol": 1.0e-7,
}
"""The ``time.*`` values "auto" stands for in the gradient flow (s and 1/s of its pseudo time)."""

STOKES_TIME_FACTORS = {
    "dt_min": 1.0e-8,
    "dt_max": 1.0,
    "t_end": 200.0,
    "equilibrium_tol": 1.0e-4,
    "shape_rate_tol": 1.0e-4,
    "drift_rate_tol": 1.0e-4,
}
"""The ``time.*`` values "auto" stands for in the Stokes model: times in units of the flow time tau (the relaxation
time eta_o R0 / (gamma + k / R0^2), :func:`electrovesicle.model.dynamics.flow_time`), rates in units of 1 / tau."""


def _auto(key: str) -> str:
    unit = "s" if key in ("dt_min", "dt_max", "t_end") else "1/s"
    scaled = "tau" if unit == "s" else "/ tau"
    gradient, stokes = GRADIENT_TIME_DEFAULTS[key], STOKES_TIME_FACTORS[key]
    return f"(auto: {gradient:g} {unit} in the gradient flow, {stokes:g} {scaled} in stokes)"


@dataclass(frozen=True)
class TimeControl(Section):
    """Adaptive BDF time stepping (paper §5.1)."""

    SECTION = "time"
    dt0: float | str = param(
        AUTO,
        "s",
        "first step; auto: chosen from trial solves so that the first error test passes "
        "(stepping.controller.initial_step)",
        lo=0,
        auto=True,
    )
    dt_min: float | str = param(
        AUTO,
        "s",
        "safety floor of the step: a run whose error test fails at every step down to it stops as failed "
        + _auto("dt_min"),
        lo=0,
        auto=True,
    )
    dt_max: float | str = param(AUTO, "s", "largest step " + _auto("dt_max"), lo=0, auto=True)
    t_end: float | str = param(
        AUTO,
        "s",
        "end time if no stop (equilibrium, steady migration, contact) comes first " + _auto("t_end"),
        lo=0,
        auto=True,
    )
    equilibrium_tol: float | str = param(
        AUTO, "1/s", "stop when |dF/dt| / |F| falls below this " + _auto("equilibrium_tol"), lo=0, auto=True
    )
    multiplier_rate_tol: float = param(
        0.0,
        "1/s",
        "equilibrium also needs |d(dp)/dt| R0^3/k and |d(gamma)/dt| R0^2/k below this on the same steps (0: off)",
        lo=0,
        lo_open=False,
    )
    shape_rate_tol: float | str = param(
        AUTO,
        "1/s",
        "equilibrium also needs |d(aspect ratio)/dt| below this on the same steps (0: off): F_bm is stationary "
        "at a sphere, so alone it misses a near-sphere that still deforms " + _auto("shape_rate_tol"),
        lo=0,
        lo_open=False,
        auto=True,
    )
    drift_rate_tol: float | str = param(
        AUTO,
        "1/s",
        "equilibrium also needs |d(centroid z)/dt| / R0 below this on the same steps (0: off): a sphere that "
        "travels passes the F_bm and shape tests " + _auto("drift_rate_tol"),
        lo=0,
        lo_open=False,
        auto=True,
    )
    migration_tol: float = param(
        1.0e-2,
        "-",
        "stop a travelling vesicle when shape, energies and speed change by less than this between two "
        "windows of whole elements of centroid displacement lasting half the bending time R0^3/(M k) together",
        lo=0,
    )
    order: int = param(2, "-", "BDF order (1 or 2)", lo=1, hi=2, lo_open=False)
    rtol: float = param(
        1.0e-3,
        "-",
        "accept a step if its error estimate (max over vertices of |C error| / max |C|) is at most this",
        lo=0,
    )
    scheme: str = param(
        "fast",
        "-",
        "fast: one solve per step, predictor (Milne) error estimate, factorization reused across steps; "
        "paper: the paper's dt vs 0.8 dt estimate and step rule, one factorization per solve; reference: "
        "the paper's estimate and rule with full Newton (fresh Jacobian every iteration, UMFPACK)",
        choices=("fast", "paper", "reference"),
    )
    linear_solver: str = param(
        "auto",
        "-",
        "sparse direct solver of the fast and paper schemes: auto (pardiso if MKL is installed, else umfpack; in "
        "the Stokes model pardiso with its scaling, matching and refinement on)",
        choices=("auto", "umfpack", "pardiso"),
    )
    grow_below: float = param(5.0e-4, "-", "paper rule: grow the step if the error is below this", lo=0)
    grow: float = param(
        1.2, "-", "paper rule: step growth factor (BDF2 is zero-stable below 1 + sqrt 2)", lo=1.0, hi=MAX_STEP_GROWTH
    )
    shrink: float = param(
        0.8, "-", "paper rule: step reduction after a rejection (and the comparison step)", lo=0, hi=1.0
    )
    failure_shrink: float = param(
        0.8,
        "-",
        "fast scheme: step reduction after a failed Newton or linear solve (as time.shrink by default; SUNDIALS' "
        "CVODE uses 0.25)",
        lo=0,
        hi=1.0,
    )
    safety: float = param(0.9, "-", "fast scheme: next dt = dt * safety * (rtol / error)^(1/(order+1))", lo=0, hi=1.0)
    max_growth: float = param(
        2.0,
        "-",
        "fast scheme: largest step growth factor per step (BDF2 is zero-stable below 1 + sqrt 2)",
        lo=1.0,
        hi=MAX_STEP_GROWTH,
    )
    step_controller: str = param(
        "predictive",
        "-",
        "fast scheme: predictive (the smaller of the elementary proposal and Gustafsson's, which also uses the "
        "previous accepted step, as in RADAU5) or elementary",
        choices=("predictive", "elementary"),
    )
    newton_tol: float = param(
        1.0e-9,
        "-",
        "reference and paper schemes: Newton stops when max |update| of C and the update of dp and gamma "
        "relative to max(|value|, 1) are below this",
        lo=0,
    )
    fast_newton_tol: float = param(
        1.0e-4,
        "-",
        "fast scheme: Newton stops when max |update| of C (or its estimated remainder) and the update of dp "
        "and gamma relative to max(|value|, 1) are below this and below 0.1 rtol",
        lo=0,
    )
    newton_max_iter: int = param(12, "-", "Newton iterations before the step is rejected", lo=1, lo_open=False)


@dataclass(frozen=True)
class Output(Section):
    """What the run folder receives."""

    SECTION = "output"
    every: int = param(10, "-", "write fields and a GIF frame every N accepted steps", lo=1, lo_open=False)
    checkpoint_every: int = param(10, "-", "write a resumable checkpoint every N accepted steps", lo=1, lo_open=False)
