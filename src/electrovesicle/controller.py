"""Step-size control: accept or reject an attempted step and choose the next step size."""

from __future__ import annotations

from dataclasses import dataclass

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


@dataclass(frozen=True)
class ErrorController:
    """Standard elementary controller for the predictor estimate of the fast scheme.

    Accept if ``error <= rtol``; the next step is ``dt * clip(safety * (rtol / error)^(1/(q+1)),
    MIN_FACTOR, max_growth)`` with q the order of the estimate (at most ``safety`` after a
    rejection). A failed Newton solve is a rejection with ``dt * shrink``.
    """

    rtol: float
    safety: float
    max_growth: float
    shrink: float
    dt_min: float
    dt_max: float
    MIN_FACTOR = 0.2

    def decide(self, error: float, dt: float, converged: bool = True, order: int = 1) -> Decision:
        if not converged or not np.isfinite(error):
            return Decision(False, dt * self.shrink)
        factor = self.safety * (self.rtol / max(error, 1e-300)) ** (1.0 / (order + 1))
        if error > self.rtol:
            return Decision(False, dt * max(self.MIN_FACTOR, min(factor, self.safety)))
        return Decision(True, min(dt * min(factor, self.max_growth), self.dt_max))
