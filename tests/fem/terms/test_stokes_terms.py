"""The Stokes model's terms in a problem (electrovesicle.fem.terms.stokes, cahn_hilliard): the layout they make,
what a remesh does with them, and a drop in the gradient flow (k = 0)."""

from __future__ import annotations

import numpy as np
import pytest

import electrovesicle as ev
from electrovesicle.fem.core.problem import PhaseFieldProblem
from electrovesicle.fem.remesh import remesh
from electrovesicle.model.config_io import load_config
from electrovesicle.observe.observables import observe
from electrovesicle.simulation.scheme import make_scheme
from electrovesicle.stepping.stepper import SolverState

COARSE = {"phase_field.b": 1e-6, "mesh.h_interface": 5e-7}


@pytest.fixture(scope="module")
def stepped():
    """A coarse drop after one implicit step of 1 us (the flow started from rest)."""
    problem = PhaseFieldProblem(load_config("drop-taylor", COARSE))
    u0 = problem.initial_state()
    stepper, _ = make_scheme(problem)
    outcome = stepper.step(SolverState(0.0, u0), 1e-6 / problem.scales.time)
    assert outcome.converged
    return problem, outcome.state.u


def test_the_stokes_layout_has_no_multiplier_but_the_pressure_mean(stepped):
    problem, _ = stepped
    assert problem.state_layout.names == ("C", "phi", "mu", "ur", "uz", "p", "p_mean")
    assert problem.state_layout.multipliers() == ["p_mean"]
    assert [t.name for t in problem.terms] == ["cahn_hilliard", "stokes", "leaky_dielectric", "volume", "area"]
    assert problem.mirror is not None and not problem.bordered  # symmetric about z = 0: the upper half


def test_the_upper_half_step_is_the_whole_meshs(stepped):
    """fem/terms/mirror.py in the Stokes model: u_r and p (order 1, its vertices' mirror map) even, u_z and phi odd.
    One step on the upper half, extended by its mirror image, is the step on the whole mesh within the Newton
    tolerance (1e-4 in C; the two Newton solves stop at different iterates: measured 2.7e-8 in C, 1.7e-5 of
    max |u_r|), and the solution is mirror-symmetric to the bit."""
    problem, u_half = stepped
    whole = PhaseFieldProblem(load_config("drop-taylor", {**COARSE, "mesh.symmetry": "none"}))
    assert whole.mirror is None
    stepper, _ = make_scheme(whole)
    outcome = stepper.step(SolverState(0.0, whole.initial_state()), 1e-6 / whole.scales.time)
    assert outcome.converged
    layout = problem.state_layout
    for name, parity in (("C", 1), ("ur", 1), ("p", 1), ("uz", -1), ("phi", -1)):
        a, b = layout.view(u_half, name), layout.view(outcome.state.u, name)
        scale = float(np.max(np.abs(b)))
        print("upper half vs whole mesh:", name, np.max(np.abs(a - b)) / scale)
        assert scale > 0.0 and np.max(np.abs(a - b)) < stepper.newton_tol * scale, name
        image = problem.mirror.image[: len(a)]
        assert np.array_equal(a[image], parity * a), name


def test_gravity_keeps_the_whole_mesh():
    """A settling drop is not symmetric about z = 0: no mirror map."""
    assert PhaseFieldProblem(load_config("drop-sediment", COARSE)).mirror is None


def test_a_remesh_moves_the_flow_and_keeps_int_c(stepped):
    """The velocity and mu move by their nodal values, the pressure is zero for the next solve to find, int C (the
    volume functional) is restored, and C on the no-flux walls is left as it was."""
    problem, u = stepped
    before = observe(problem, u)
    new, (moved,) = remesh(problem, [u], before.contour / problem.scales.length)
    after = observe(new, moved)
    assert after.values["volume_functional_m3"] == pytest.approx(before.values["volume_functional_m3"], rel=1e-10)
    speed = before.values["max_velocity_m_per_s"]
    assert after.values["max_velocity_m_per_s"] == pytest.approx(speed, rel=0.05)
    assert not np.any(new.state_layout.view(moved, "p"))
    assert new.state_layout.value(moved, "p_mean") == problem.state_layout.value(u, "p_mean")
    stepper, _ = make_scheme(new)
    assert stepper.step(SolverState(1e-6 / new.scales.time, moved), 1e-7 / new.scales.time).converged


def test_a_drop_in_the_gradient_flow_runs_and_stops_on_its_free_energy():
    """k = 0 in the gradient flow (with the localized volume density, which it needs): the energy unit is
    gamma (1 um)^2, the equilibrium test reads free_energy_J (the surface energy; F_bm is zero), the migration window
    uses gamma R0^2 for k."""
    sets = {**COARSE, "dynamics.kind": "gradient", "constraints.volume_functional": "localized", "time.t_end": 1e-3}
    config = load_config("drop", sets)
    result = ev.run(config)
    last = result.history[-1]
    assert last["bending_energy_J"] == 0.0 and last["free_energy_J"] == last["surface_energy_J"] > 0.0
    assert result.summary["dynamics_kind"] == "gradient" and result.stats.failed_solves == 0


def test_the_stokes_newton_matrix_is_factored_by_the_safeguarded_pardiso():
    """time.linear_solver = "auto" in the Stokes model: PARDISO with its safeguards where MKL is installed
    (docs/decisions.md#stokes-solver), UMFPACK otherwise; an explicit choice is kept."""
    from electrovesicle.stepping.linear_solver import PARDISO_SAFE_TYPE, available_solvers

    stepper, _ = make_scheme(PhaseFieldProblem(load_config("drop-taylor", COARSE)))
    assert stepper.jacobian.solver == (PARDISO_SAFE_TYPE if "pardiso" in available_solvers() else "umfpack")
    chosen, _ = make_scheme(PhaseFieldProblem(load_config("drop-taylor", {**COARSE, "time.linear_solver": "umfpack"})))
    assert chosen.jacobian.solver == "umfpack"
