"""Step-size control: accept or reject an attempted step and choose the next step size."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Decision", "ErrorController", "PaperController", "initial_step"]

PROBES = 4
"""Trial solves of :func:`initial_step` at most."""
PROBE_JUMP = 1.0e3
"""A probe's step is at most this factor away from the previous probe's."""


def initial_step(
    change: Callable[[float], float | None],
    rtol: float,
    shrink: float,
    safety: float,
    dt_min: float,
    dt_max: float,
    dt_guess: float,
) -> float:
    """The first step size, chosen from trial solves as SUNDIALS' CVODE (CVHin) does from its ODE right side.

    The first step of every scheme is tested with the paper's comparison of a step dt with one of
    ``shrink * dt`` from the same state: for a change of C that grows as dt^alpha that error is
    ``(1 - shrink^alpha) * delta(dt)``, with delta(dt) the relative change max|C(dt) - C0| / max|C| of one
    implicit Euler step. The target change is therefore ``safety * rtol / (1 - shrink)`` (alpha = 1, the
    largest alpha <= 1 gives; an initial layer, alpha < 1, makes the first step's error smaller still).
    Starting from ``dt_guess``, each probe measures delta, the power alpha is fitted from the last two probes
    (1 for the first), and the next probe is the step where the fit reaches the target, until a probe lies
    within a factor two of the target (that probe's step is returned) or :data:`PROBES` solves are spent (the
    larger of the last fit's step and the largest probe below the target is returned; the error test then
    decides). A failed probe (Newton, solver) retries ten times smaller, and later probes stay below it; if the
    probes run out on a failure, the largest probe that passed is returned, not the untested retry (fig10's 2 kV/m
    level on the converged mesh: probes passed up to 0.187 s and failed at 100 s, and from a first step of 10 s,
    shrunk by 0.8 per failed attempt, the run had no accepted step after 18 min).

    Args:
        change: delta(dt) of one implicit Euler step from the initial state, or None if the solve failed.
        rtol: the error test's tolerance (``time.rtol``).
        shrink: the comparison step's factor (``time.shrink``).
        safety: fraction of the target aimed at (``time.safety``).
        dt_min: smallest step; dt_max: largest step (solver time units, as dt_guess).
        dt_guess: first probe.

    Returns:
        The first step, in [dt_min, dt_max].
    """
    target = safety * rtol / (1.0 - shrink)
    dt = min(max(dt_guess, dt_min), dt_max)
    passed = 0.0  # largest probe whose change was below the target
    failed = math.inf  # smallest probe whose solve failed
    previous: tuple[float, float] | None = None
    untested_retry = False  # dt is a failed probe's tenth, not a fit: it may lie far above every probe that passed
    for _ in range(PROBES):
        delta = change(dt)
        if delta is None or not math.isfinite(delta):
            failed = min(failed, dt)
            dt = max(dt / 10.0, dt_min)
            untested_retry = True
            continue
        untested_retry = False
        if 0.5 * target <= delta <= target or (delta < target and dt >= dt_max):
            return dt
        if delta < target:
            passed = max(passed, dt)
        power = 1.0
        if previous is not None and previous[1] > 0.0 and delta > 0.0 and previous[0] != dt:
            power = math.log(delta / previous[1]) / math.log(dt / previous[0])
            power = min(max(power, 0.1), 2.0)
        previous = (dt, delta)
        factor = (target / delta) ** (1.0 / power) if delta > 0.0 else PROBE_JUMP
        proposal = dt * min(max(factor, 1.0 / PROBE_JUMP), PROBE_JUMP)
        if proposal >= failed:  # stay below a step whose solve failed
            proposal = math.sqrt(dt * failed)
        dt = min(max(proposal, dt_min), dt_max)
    if untested_retry and passed > 0.0:
        return passed
    best = max(passed, dt) if dt < failed else passed
    return max(best, dt_min)


@dataclass(frozen=True)
class Decision:
    accept: bool
    next_dt: float


@dataclass(frozen=True)
class PaperController:
    """The paper's rule (§5.1): accept if err <= rtol; grow by ``grow`` if err < grow_below;
    otherwise retry at ``shrink * dt``. A failed Newton solve (``converged=False``) is a rejection.

    All step sizes in the caller's time unit.
    """

    rtol: float
    grow_below: float
    grow: float
    shrink: float
    dt_min: float
    dt_max: float

    def memory(self) -> tuple[float, ...]:
        """What a checkpoint must keep for the next decision to be the same after a resume (nothing)."""
        return ()

    def restore(self, memory: tuple[float, ...]) -> None:
        """Inverse of :meth:`memory`."""

    def decide(self, error: float, dt: float, converged: bool = True, order: int = 1) -> Decision:
        if not converged or not error <= self.rtol:
            return Decision(False, dt * self.shrink)
        next_dt = dt * self.grow if error < self.grow_below else dt
        return Decision(True, min(next_dt, self.dt_max))


@dataclass
class ErrorController:
    """Standard elementary controller for the predictor estimate of the fast scheme.

    Accept if ``error <= rtol``; the next step is ``dt * clip(safety * (rtol / error)^(1/k),
    MIN_FACTOR, max_growth)`` (at most ``safety`` after a rejection), where k = q + 1 is the
    asymptotic power of the local error (q the order of the estimate). A failed Newton or linear solve is a
    rejection with ``dt * failure_shrink`` (``time.failure_shrink``).

    When the same step is rejected twice, the two attempts measure the power directly,
    k = log(err_1 / err_2) / log(dt_1 / dt_2), and that value (clamped to [MIN_POWER, q + 1]) replaces
    q + 1. In the initial layer of a run the error falls only as dt^0.4-0.6, so the asymptotic power
    asks for one rejection after another (7 in a row on Case I; docs/performance.md).

    With ``predictive`` (Gustafsson's predictive controller as in RADAU5, Hairer & Wanner IV.8), every
    accepted step after the first also proposes ``dt * safety * (dt / dt_prev) * (rtol / error)^(1/k) *
    (error_prev / error)^(1/k)``, with dt_prev and error_prev those of the previous accepted step (rejections
    in between leave them, as in RADAU5), and the smaller of the two proposals is taken. Where the error
    grows from step to step, the step stops growing before the error test fails; this removes 45 % of the
    rejections of the fig6 ramp (docs/performance.md).
    """

    rtol: float
    safety: float
    max_growth: float
    failure_shrink: float
    dt_min: float
    dt_max: float
    predictive: bool = True
    MIN_FACTOR = 0.2
    MIN_POWER = 0.25
    MIN_PREVIOUS_ERROR = 1e-2
    """error_prev / rtol is floored at this (RADAU5's value), so a very accurate step does not block growth."""
    _rejected: list[tuple[float, float]] = field(default_factory=list, repr=False, compare=False)
    _accepted: tuple[float, float] | None = field(default=None, repr=False, compare=False)

    def decide(self, error: float, dt: float, converged: bool = True, order: int = 1) -> Decision:
        if not converged or not np.isfinite(error):
            self._rejected.clear()
            return Decision(False, dt * self.failure_shrink)
        power = float(order + 1)
        if error > self.rtol:
            power = self._observed_power(dt, error, power)
            self._rejected.append((dt, error))
            factor = self.safety * (self.rtol / error) ** (1.0 / power)
            return Decision(False, dt * max(self.MIN_FACTOR, min(factor, self.safety)))
        self._rejected.clear()
        ratio = self.rtol / max(error, 1e-300)
        factor = min(self.safety * ratio ** (1.0 / power), self.max_growth)
        if self.predictive and self._accepted is not None:
            dt_previous, ratio_previous = self._accepted
            predicted = self.safety * (dt / dt_previous) * (ratio * ratio / ratio_previous) ** (1.0 / power)
            factor = min(factor, max(predicted, self.MIN_FACTOR))
        self._accepted = (dt, 1.0 / max(1.0 / ratio, self.MIN_PREVIOUS_ERROR))
        return Decision(True, min(dt * factor, self.dt_max))

    def memory(self) -> tuple[float, ...]:
        """(dt, rtol / error) of the last accepted step, which the predictive proposal needs; () before it.

        Checkpoints are written after accepted steps, when the rejection memory is empty.
        """
        return self._accepted or ()

    def restore(self, memory: tuple[float, ...]) -> None:
        """Inverse of :meth:`memory`."""
        self._accepted = (float(memory[0]), float(memory[1])) if len(memory) == 2 else None

    def _observed_power(self, dt: float, error: float, asymptotic: float) -> float:
        """k of err ~ dt^k from the previous rejection of this step, or ``asymptotic`` if none fits."""
        if not self._rejected:
            return asymptotic
        dt_before, error_before = self._rejected[-1]
        if not (dt_before > dt and error_before > error):
            return asymptotic
        power = math.log(error_before / error) / math.log(dt_before / dt)
        return min(max(power, self.MIN_POWER), asymptotic)
