"""Step-size control: accept or reject an attempted step and choose the next step size."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Decision", "PaperController"]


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

    def decide(self, error: float, dt: float, converged: bool = True) -> Decision:
        if not converged or not error <= self.rtol:
            return Decision(False, dt * self.shrink)
        next_dt = dt * self.grow if error < self.grow_below else dt
        return Decision(True, min(next_dt, self.dt_max))
