"""The "maxwell" model in the gradient flow (issue 6; docs/model.md §12.4)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import TINY

from electrovesicle import load_preset
from electrovesicle.config_io import apply_overrides
from electrovesicle.driver import simulate
from electrovesicle.maxwell_coupling import interface_weight
from electrovesicle.problem import PhaseFieldProblem

SHORT = [*TINY, "time.t_end=4.0"]


def test_interface_weight_integrates_to_one_across_the_profile():
    """int g(C) dC = 1 over [-1, 1], so int t g(C) dC/dn dn = t: the traction's work per displaced volume."""
    C = np.linspace(-1.0, 1.0, 200001)
    assert np.trapezoid(interface_weight(C), C) == pytest.approx(1.0, abs=1e-9)


def test_maxwell_mode_without_field_is_bitwise_the_field_free_flow():
    """E0 = 0: the traction field is identically 0, the term adds exact zeros: same states bit for bit."""
    paper = simulate(apply_overrides(load_preset("cell-case1"), SHORT))
    maxwell = simulate(apply_overrides(load_preset("cell-case1"), [*SHORT, "field.model=maxwell"]))
    assert maxwell.problem.maxwell is not None and paper.problem.maxwell is None
    assert paper.stats.steps == maxwell.stats.steps >= 3
    assert np.array_equal(paper.state.u, maxwell.state.u)


def test_maxwell_mode_has_no_potential_unknown_and_a_nonzero_traction():
    """With a field, phi is not part of the implicit system (no paper F_dm/F_fm) and t_n is set from the state."""
    config = apply_overrides(load_preset("cell-case2"), [*TINY, "field.model=maxwell"])
    problem = PhaseFieldProblem(config)
    assert not problem.field_on and problem.electric is None
    assert problem.maxwell is not None
    u = problem.initial_state()
    problem.maxwell.update(u)
    t = problem.maxwell.traction.vec.FV().NumPy()
    assert np.max(np.abs(t)) > 0.0
    top = problem.maxwell.last
    assert top is not None
    # DC, nearly insulating membrane: t_n ~ 0 at the poles (E_n ~ 0, E_t = 0) and -eps E_t^2 / 2 < 0 at the
    # equator: a positive P2 part, pulling towards a prolate shape
    assert top.traction[0] > top.traction[len(top.traction) // 2]
