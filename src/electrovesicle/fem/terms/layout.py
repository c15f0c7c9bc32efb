"""The named state layout: which unknowns a state vector holds, where, and in which spaces.

The state is one vector u of a compound finite element space. Its slots come from the terms
(:class:`~electrovesicle.fem.terms.base.Slot`); :data:`ORDER` fixes where the slots of today's terms go, so a state
vector (and a checkpoint written by an earlier version) keeps its numbering whatever terms a run has: C, P, the
multipliers dp and gamma, then phi and S. Slots of other terms follow in the order of their terms. Nothing outside
this module addresses the vector by position: ``layout.view(u, "phi")``, ``layout.component(gf, "S")``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import ngsolve as ng
import numpy as np

from .base import Slot

__all__ = ["ORDER", "StateLayout"]

ORDER = ("C", "P", "dp", "gamma", "phi", "S")
"""Where the slots of the phase-field and paper-field terms sit (a state file's numbering, stable across versions)."""


def _ordered(slots: Sequence[Slot]) -> list[Slot]:
    names = [slot.name for slot in slots]
    if len(set(names)) != len(names):
        raise ValueError(f"two terms declare the same unknown: {names}")
    known = sorted((s for s in slots if s.name in ORDER), key=lambda s: ORDER.index(s.name))
    return known + [s for s in slots if s.name not in ORDER]


class StateLayout:
    """The slots of a state vector by name, their spaces and offsets.

    Args:
        slots: the unknowns, from the problem's terms.
    """

    def __init__(self, slots: Sequence[Slot]) -> None:
        self.slots = tuple(_ordered(slots))
        self.names = tuple(slot.name for slot in self.slots)
        self.space = ng.FESpace([slot.space for slot in self.slots])
        sizes = [slot.space.ndof for slot in self.slots]
        starts = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self._range = {
            name: slice(int(a), int(b)) for name, a, b in zip(self.names, starts[:-1], starts[1:], strict=True)
        }

    @property
    def ndof(self) -> int:
        return int(self.space.ndof)

    def __contains__(self, name: object) -> bool:
        return name in self._range

    def slot(self, name: str) -> Slot:
        return self.slots[self.names.index(name)]

    def offset(self, name: str) -> int:
        """Index of the first entry of ``name`` in a state vector."""
        return int(self._range[name].start)

    def range(self, name: str) -> slice:
        """The entries of ``name`` in a state vector."""
        return self._range[name]

    def view(self, u: np.ndarray, name: str) -> np.ndarray:
        """The entries of ``name`` in u (a view)."""
        return u[self._range[name]]

    def value(self, u: np.ndarray, name: str) -> float:
        """The value of the multiplier ``name`` in u."""
        return float(u[self.offset(name)])

    def component(self, gf: ng.GridFunction, name: str) -> Any:
        """The component of ``name`` of a GridFunction (or trial/test function list) of :attr:`space`."""
        return gf.components[self.names.index(name)]

    def components(self, gf: ng.GridFunction) -> dict[str, Any]:
        """Every component of a GridFunction of :attr:`space`, by name."""
        return {name: gf.components[i] for i, name in enumerate(self.names)}

    def trial_and_test(self) -> tuple[dict[str, Any], dict[str, Any]]:
        """The trial and test functions of :attr:`space`, by name."""
        trial, test = self.space.TrialFunction(), self.space.TestFunction()
        return dict(zip(self.names, trial, strict=True)), dict(zip(self.names, test, strict=True))

    def multipliers(self) -> list[str]:
        """The names of the multiplier slots, in layout order."""
        return [slot.name for slot in self.slots if slot.is_multiplier]

    def indices(self, multipliers: bool) -> np.ndarray:
        """The state-vector indices of the multiplier slots (or of all the others), in layout order."""
        parts = [
            np.arange(r.start, r.stop)
            for s, r in zip(self.slots, self._range.values(), strict=True)
            if s.is_multiplier == multipliers
        ]
        return np.concatenate(parts) if parts else np.zeros(0, dtype=int)

    def mirror_blocks(self) -> tuple[tuple[int, int, int], ...]:  # mirror.Block
        """(offset, parity, size) of every mirrored field (the multipliers are not mirrored)."""
        return tuple((self.offset(s.name), s.parity, s.space.ndof) for s in self.slots if not s.is_multiplier)

    def without_multipliers(self) -> StateLayout:
        """The layout of the fields alone (the bordered Newton matrix's space)."""
        return StateLayout([slot for slot in self.slots if not slot.is_multiplier])
