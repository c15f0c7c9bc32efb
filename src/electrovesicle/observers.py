"""Observers that plug into the driver: progress bar, steady-state stop, logging."""

from __future__ import annotations

import logging
from typing import Any

from tqdm import tqdm

from .observables import EV, Snapshot

__all__ = ["LogObserver", "ProgressBar", "SteadyStateStop", "StopObserver"]

log = logging.getLogger("electrovesicle")


class StopObserver:
    """Base of the stops: they only answer ``handle``; ``initialize`` and ``finalize`` do nothing."""

    def initialize(self, context: Any) -> None:
        pass

    def finalize(self, context: Any, result: Any) -> None:
        pass


class SteadyStateStop(StopObserver):
    """Stop when |dF_bm/dt| / |F_bm| < tol (1/s) on ``patience`` consecutive accepted steps.

    Stateless: it reads the history, so a resumed run decides exactly as an uninterrupted one.

    Args:
        tol: relative energy change per unit time, 1/s (``time.equilibrium_tol``).
        patience: consecutive steps that must satisfy it.
    """

    def __init__(self, tol: float, patience: int = 3) -> None:
        self.tol = tol
        self.patience = patience

    def _quiet(self, old: dict[str, float], new: dict[str, float]) -> bool:
        e_new, e_old = new["bending_energy_J"], old["bending_energy_J"]
        return abs(e_new - e_old) < self.tol * max(abs(e_new), 1e-300) * new["dt_s"]

    def handle(self, context: Any, snapshot: Snapshot) -> str | None:
        rows = context.history[-(self.patience + 1) :]
        if len(rows) < self.patience + 1:
            return None
        quiet = all(self._quiet(a, b) for a, b in zip(rows[:-1], rows[1:], strict=True))
        return "equilibrium" if quiet else None


class ProgressBar:
    """A tqdm bar over simulated time showing t, dt and F_bm."""

    def __init__(self, disable: bool = False) -> None:
        self.disable = disable
        self._bar: Any = None

    def initialize(self, context: Any) -> None:
        self._bar = tqdm(
            total=context.config.time.t_end,
            unit="s",
            disable=self.disable,
            leave=True,
            bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} s [{elapsed}] {postfix}",
        )

    def handle(self, context: Any, snapshot: Snapshot) -> str | None:
        rec = context.history[-1]
        self._bar.n = rec["time_s"]
        self._bar.set_postfix_str(f"dt={rec['dt_s']:.3g} s F_bm={rec['bending_energy_J'] / EV:.4g} eV")
        return None

    def finalize(self, context: Any, result: Any) -> None:
        self._bar.close()


class LogObserver:
    """Logs each accepted step at DEBUG and the outcome at INFO."""

    def initialize(self, context: Any) -> None:
        log.info("start: %d C-P dofs", context.problem.space.ndof)

    def handle(self, context: Any, snapshot: Snapshot) -> str | None:
        rec = context.history[-1]
        log.debug("t=%.4g s dt=%.3g s F_bm=%.6g eV", rec["time_s"], rec["dt_s"], rec["bending_energy_J"] / EV)
        return None

    def finalize(self, context: Any, result: Any) -> None:
        s = result.stats
        log.info("%s after %d steps (%d rejected) in %.1f s", result.status, s.steps, s.rejected_steps, s.wall_time_s)
