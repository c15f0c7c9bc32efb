"""Step-size control: accept or reject an attempted step and choose the next step size."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Decision", "ErrorController", "PaperController"]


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
    asymptotic power of the local error (q the order of the estimate). A failed Newton solve is a
    rejection with ``dt * shrink``.

    When the same step is rejected twice, the two attempts measure the power directly,
    k = log(err_1 / err_2) / log(dt_1 / dt_2), and that value (clamped to [MIN_POWER, q + 1]) replaces
    q + 1. In the initial layer of a run the error falls only as dt^0.4-0.6, so the asymptotic power
    asks for one rejection after another (7 in a row on Case I; docs/performance.md).
    """

    rtol: float
    safety: float
    max_growth: float
    shrink: float
    dt_min: float
    dt_max: float
    MIN_FACTOR = 0.2
    MIN_POWER = 0.25
    _rejected: list[tuple[float, float]] = field(default_factory=list, repr=False, compare=False)

    def decide(self, error: float, dt: float, converged: bool = True, order: int = 1) -> Decision:
        if not converged or not np.isfinite(error):
            self._rejected.clear()
            return Decision(False, dt * self.shrink)
        power = float(order + 1)
        if error > self.rtol:
            power = self._observed_power(dt, error, power)
            self._rejected.append((dt, error))
            factor = self.safety * (self.rtol / error) ** (1.0 / power)
            return Decision(False, dt * max(self.MIN_FACTOR, min(factor, self.safety)))
        self._rejected.clear()
        factor = self.safety * (self.rtol / max(error, 1e-300)) ** (1.0 / power)
        return Decision(True, min(dt * min(factor, self.max_growth), self.dt_max))

    def _observed_power(self, dt: float, error: float, asymptotic: float) -> float:
        """k of err ~ dt^k from the previous rejection of this step, or ``asymptotic`` if none fits."""
        if not self._rejected:
            return asymptotic
        dt_before, error_before = self._rejected[-1]
        if not (dt_before > dt and error_before > error):
            return asymptotic
        power = math.log(error_before / error) / math.log(dt_before / dt)
        return min(max(power, self.MIN_POWER), asymptotic)
