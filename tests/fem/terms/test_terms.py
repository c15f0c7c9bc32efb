"""The terms of the problem one by one: their slots, rows, columns and observables (fem/terms/, fem/core/)."""

from __future__ import annotations

import ngsolve as ng
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from electrovesicle.fem.core.initial_shape import default_layout, initial_contour, initial_distance
from electrovesicle.fem.core.observation import TMV_TOP
from electrovesicle.fem.core.problem import PhaseFieldProblem
from electrovesicle.fem.core.selection import choose_terms
from electrovesicle.fem.forms import phase_field as forms
from electrovesicle.fem.forms.bundle import Bundle
from electrovesicle.fem.mesh.interface import InterfaceMesh
from electrovesicle.fem.terms.base import Slot
from electrovesicle.fem.terms.bending import BendingFlow
from electrovesicle.fem.terms.constraints import AreaConstraint, VolumeConstraint
from electrovesicle.fem.terms.layout import ORDER, StateLayout
from electrovesicle.fem.terms.linear_rows import LinearRows
from electrovesicle.fem.terms.mirror import HalfPlane
from electrovesicle.fem.terms.paper_field import PaperField
from electrovesicle.fem.terms.projection import ScalarProjection
from electrovesicle.model.config_io import apply_overrides, load_preset
from electrovesicle.model.scaling import Dimensionless

COARSE = ["phase_field.b=1e-6", "mesh.h_interface=5e-7"]


def _problem(preset: str, *sets: str) -> PhaseFieldProblem:
    return PhaseFieldProblem(apply_overrides(load_preset(preset), [*COARSE, *sets]))


@pytest.fixture(scope="module")
def mesh():
    return ng.Mesh(ng.unit_square.GenerateMesh(maxh=0.25))


@settings(max_examples=25, deadline=None)
@given(st.permutations(["phi", "gamma", "C", "extra", "dp", "P"]))
def test_the_layout_numbers_the_known_slots_in_order_whatever_the_terms_order(mesh, names):
    scalar, number = ng.H1(mesh, order=2), ng.NumberSpace(mesh)
    slots = [Slot(n, number, 0, "copy") if n in ("dp", "gamma") else Slot(n, scalar) for n in names]
    layout = StateLayout(slots)
    assert layout.names == ("C", "P", "dp", "gamma", "phi", "extra")
    assert [n for n in layout.names if n in ORDER] == [n for n in ORDER if n in names]
    covered = np.concatenate([np.arange(layout.range(n).start, layout.range(n).stop) for n in layout.names])
    assert np.array_equal(covered, np.arange(layout.ndof))  # the slots tile the vector
    assert layout.multipliers() == ["dp", "gamma"]
    assert np.array_equal(layout.indices(multipliers=True), [2 * scalar.ndof, 2 * scalar.ndof + 1])
    fields = layout.without_multipliers()
    assert fields.names == ("C", "P", "phi", "extra") and fields.ndof == layout.ndof - 2
    names = ("C", "P", "phi", "extra")
    assert layout.mirror_blocks() == tuple((layout.offset(n), 1, layout.slot(n).space.ndof) for n in names)
    u = np.arange(layout.ndof, dtype=float)
    assert layout.value(u, "gamma") == 2 * scalar.ndof + 1 and layout.view(u, "P")[0] == scalar.ndof


def test_the_layout_refuses_a_slot_declared_twice(mesh):
    space = ng.H1(mesh, order=1)
    with pytest.raises(ValueError, match="same unknown"):
        StateLayout([Slot("C", space), Slot("C", space)])


@pytest.mark.parametrize(
    ("preset", "sets", "names", "slots"),
    [
        ("cell-case1", [], ["gradient_flow", "bending", "volume", "area"], ("C", "P", "dp", "gamma")),
        (
            "cell-case2",
            [],
            ["gradient_flow", "bending", "paper_field", "volume", "area"],
            ("C", "P", "dp", "gamma", "phi"),
        ),
        (
            "cell-case3",
            [],
            ["gradient_flow", "bending", "paper_field", "volume", "area"],
            ("C", "P", "dp", "gamma", "phi", "S"),
        ),
        ("cell-case2", ["field.E0=0"], ["gradient_flow", "bending", "volume", "area"], ("C", "P", "dp", "gamma")),
        (
            "cell",
            ["field.model=maxwell"],
            ["gradient_flow", "bending", "maxwell_traction", "volume", "area"],
            ("C", "P", "dp", "gamma"),
        ),
    ],
)
def test_the_config_chooses_the_terms(preset, sets, names, slots):
    problem = _problem(preset, *sets)
    assert [t.name for t in problem.terms] == names == [t.name for t in choose_terms(problem)]
    assert problem.state_layout.names == slots
    assert problem.field_on == ("phi" in slots) and problem.flexoelectric == ("S" in slots)
    kinds = {"bending": BendingFlow, "volume": VolumeConstraint, "area": AreaConstraint, "paper_field": PaperField}
    assert all(isinstance(t, kinds[t.name]) for t in problem.terms if t.name in kinds)


def test_the_constraint_rows_hold_the_functionals_and_free_multipliers_their_values():
    problem = _problem("cell-case1", "constraints.area=free", "constraints.tension=2e-8")
    u = problem.initial_state()
    problem.set_solution(u)
    state = problem.residual_bundle(problem.state_layout.components(problem.solution), {})
    volume_row = problem.volume.constraints(state)["dp"]
    assert problem.integrate(volume_row * problem.r) == pytest.approx(0.0, abs=1e-9 * problem.target_volume)
    gamma = problem.area.constraints(state)["gamma"]  # (gamma - tension) / domain measure, gamma = 0 here
    tension = 2e-8 / problem.scales.tension
    assert problem.integrate(gamma * problem.r) == pytest.approx(-tension, rel=1e-12, abs=0.0)
    f = problem.functionals(u).values
    assert f["surface_tension_N_per_m"] == 0.0 and f["osmotic_pressure_Pa"] == 0.0
    held = 2 * np.pi * problem.target_volume * problem.scales.volume
    assert f["volume_functional_m3"] == pytest.approx(held, rel=2e-14, abs=0.0)  # measured 3.8e-15, 2026-12-25


def test_the_multiplier_columns_are_the_c_rows_derivatives():
    """The bordered matrix's columns (the constraint terms' ``columns``) against the C row's change with dp, gamma."""
    problem = _problem("cell-case1", "constraints.volume_functional=localized", "constraints.area_functional=symmetric")
    u = problem.initial_state()
    problem.set_solution(u)
    gf = problem.state_layout.components(problem.solution)
    v = problem.scalar_space.TestFunction()
    held = {"dp": ng.Parameter(0.0), "gamma": ng.Parameter(0.0)}
    w = problem.residual_bundle({**gf, **held}, {"C": v})
    columns = problem.columns(w)

    def c_row() -> np.ndarray:
        reaction = problem.residual_bundle({**gf, **held}, {"C": v})
        form = ng.LinearForm((reaction.reaction * v + reaction.flux * ng.grad(v)) * ng.x * ng.dx(bonus_intorder=4))
        return np.array(form.Assemble().vec.FV().NumPy())

    base = c_row()
    for name, column in zip(("dp", "gamma"), columns, strict=True):
        held[name].Set(1.0)
        change = c_row() - base
        held[name].Set(0.0)
        expected = ng.LinearForm(column * ng.x * ng.dx(bonus_intorder=4)).Assemble().vec.FV().NumPy()
        np.testing.assert_allclose(change, expected, rtol=0, atol=1e-12 * np.max(np.abs(expected)))


def test_the_bending_term_gives_the_discrete_P_and_the_bending_energy():
    problem = _problem("cell-case1")
    u = problem.initial_state()
    P = problem.state_layout.view(u, "P")
    bending = problem.term("bending")
    again = bending.project_P(problem.field("C"), problem.nd.b, problem.nd.c0).FV().NumPy()
    # the mass matrix's CG solve: measured 6.2e-12 (2026-12-25, 0.30.0)
    assert np.max(np.abs(again - P)) <= 3e-11 * np.max(np.abs(P))
    energy = problem.functionals(u).energies["bending"]
    density = forms.bending_energy_density(problem.field("P"), 1.0, problem.nd.b)
    by_hand = 2 * np.pi * problem.integrate(density * problem.r) * problem.scales.energy
    assert energy == pytest.approx(by_hand, rel=4e-15, abs=0.0)  # measured 7.8e-16
    # Helfrich's sphere (k/2)(2/R - c0)^2 4 pi R^2 at coarse b: measured +0.33 % (2026-12-25, 0.30.0)
    m, R = problem.config.membrane, problem.config.geometry.R0
    assert energy == pytest.approx(m.k / 2 * (2 / R - m.c0) ** 2 * 4 * np.pi * R**2, rel=0.01, abs=0.0)


def test_the_paper_field_term_reports_the_transmembrane_voltages():
    problem = _problem("cell-case2")
    u = problem.initial_state()
    values = problem.functionals(u).values
    top, bottom = problem.transmembrane_voltages(u)
    assert values[TMV_TOP] == top and top > 0 > bottom  # the field drops across the poles with opposite signs
    assert top == pytest.approx(-bottom, rel=1e-3)  # a centred sphere


def test_the_projection_reproduces_a_field_of_its_space(mesh):
    space = ng.H1(mesh, order=2, dirichlet="left|right|top|bottom")
    f = ng.GridFunction(space)
    f.Set(ng.sin(np.pi * ng.x) * ng.sin(np.pi * ng.y))
    f.vec.FV().NumPy()[~np.array(space.FreeDofs(), dtype=bool)] = 0.0  # the projection's box values
    for triangles in (True, False):  # Jacobi-CG and UMFPACK; measured 1.7e-14 and 1.2e-14 (2026-12-25, 0.30.0)
        projected = ScalarProjection(space, ng.dx(bonus_intorder=4), ng.dx(bonus_intorder=4), triangles)(f)
        assert np.max(np.abs(projected.FV().NumPy() - f.vec.FV().NumPy())) < 8e-14


def test_the_half_plane_is_chosen_only_for_a_symmetric_run_and_integrates_even_integrands_twice():
    config = apply_overrides(load_preset("cell-case1"), COARSE)
    nd = Dimensionless.from_config(config)
    layout = default_layout(config, nd)
    assert isinstance(layout, InterfaceMesh) and len(initial_contour(config, nd, initial_distance(config, nd))) > 10
    assert HalfPlane.eligible(layout, "mirror", 0.0, 0.0)
    assert not HalfPlane.eligible(layout, "none", 0.0, 0.0)
    assert not HalfPlane.eligible(layout, "mirror", 1e-3, 0.0) and not HalfPlane.eligible(layout, "mirror", 0.0, 1.0)
    problem = PhaseFieldProblem(config, layout)
    assert problem.mirror is not None
    integrand = ng.x * ng.y * ng.y
    whole = ng.Integrate(integrand, problem.mesh, order=6)
    assert problem.domain.integrate_even([integrand, 2 * integrand], 6, even=True)[1] == pytest.approx(
        2 * whole, rel=1e-12
    )
    problem.drop_symmetry()
    assert problem.domain.weight is problem.r


def test_a_bundle_reads_its_fields_then_its_derived_fields_then_the_parameters():
    w = Bundle({"C": 0.5}, Dimensionless.from_config(load_preset("cell-case1")), extra={"dC_dt": 2.0})
    assert w.C == 0.5 and w.dC_dt == 2.0 and w.b == pytest.approx(0.5) and not w.has_test("C")


def test_the_linear_rows_are_the_flow_rows_linear_parts():
    """M and K of fem/terms/linear_rows.py against the rows they stand for, assembled as forms (fem/forms/)."""
    problem = _problem("cell-case1")
    u = problem.initial_state()
    space, b = problem.scalar_space, problem.nd.b
    tension = problem.area.tension_coefficient
    rows = LinearRows(space, ng.x, ng.dx(bonus_intorder=4), forms.alpha3(1.0, b), tension)
    rng = np.random.default_rng(5)
    history, rate, gamma = rng.standard_normal(space.ndof), 3.0, 0.7
    x = problem.state_layout.without_multipliers()
    state = np.zeros(x.ndof)
    state[x.range("C")], state[x.range("P")] = problem.state_layout.view(u, "C"), problem.state_layout.view(u, "P")
    got = np.zeros(x.ndof)
    rows.add_to_residual(got, state, rate, history, gamma)
    gf, hist = ng.GridFunction(x.space), ng.GridFunction(space)
    gf.vec.FV().NumPy()[:] = state
    hist.vec.FV().NumPy()[:] = history
    fields = x.components(gf)
    C, P = fields["C"], fields["P"]
    tests = dict(zip(x.names, x.space.TestFunction(), strict=True))
    v, q = tests["C"], tests["P"]
    integrand = (
        (rate * C + hist) * v
        - ng.grad(P) * ng.grad(v)
        + gamma * tension * ng.grad(C) * ng.grad(v)
        + P * q
        + forms.alpha3(1.0, b) * ng.grad(C) * ng.grad(q)
    )
    expected = ng.LinearForm(integrand * ng.x * ng.dx(bonus_intorder=4)).Assemble().vec.FV().NumPy()
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-11 * np.max(np.abs(expected)))
