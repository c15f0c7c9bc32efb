"""Starting a run: from the configured initial state, or resuming a checkpoint on the mesh it was written on."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..fem.core.initial_shape import default_layout
from ..fem.core.problem import PhaseFieldProblem
from ..fem.core.selection import TermFactory
from ..fem.mesh.interface import MIRRORED, REFINEMENTS
from ..io.state_io import load_state_C, load_state_multipliers, state_contour
from ..model.parameters import Config
from ..model.scaling import Dimensionless
from ..observe.observables import Snapshot, observe
from ..observe.records import Context, RunStats
from ..observe.status import Stop
from ..stepping.stepper import SolverState
from .events import move_to_new_mesh, needs_remesh
from .integration import Integration, history_row
from .scheme import first_step, make_scheme
from .traction import TractionRefresh

if TYPE_CHECKING:
    from ..io.checkpoint import Checkpoint

__all__ = ["begin"]


@dataclass(frozen=True)
class _Origin:
    """The first state of a run on its problem, with what the run carries from before it (a checkpoint's)."""

    problem: PhaseFieldProblem
    state: SolverState
    snapshot: Snapshot
    stats: RunStats
    history: list[dict[str, float]]
    dt: float  # s, the last accepted step (0 for a new run)
    next_dt: float  # solver units, the checkpoint's next step (0 for a new run)


def _problem(config: Config, resume: Checkpoint | None, terms: Sequence[TermFactory]) -> PhaseFieldProblem:
    """The problem on the mesh of the first state: the box, an adaptive mesh around the state of
    ``initial.from_run``, or the checkpoint's mesh rebuilt as it was made."""
    contour = None if resume is None else resume.mesh_contour  # the mesh the checkpoint's state lives on
    if resume is None and config.initial.shape == "from" and config.mesh.kind == "adaptive":
        contour = state_contour(config.initial.from_run)  # an adaptive run's state: start on its mesh
    nd = Dimensionless.from_config(config)
    refinements, mirrored = REFINEMENTS, MIRRORED
    if resume is not None and resume.mesh_contour is not None:  # rebuilt as the checkpoint's mesh
        refinements, mirrored = resume.mesh_refinements, resume.mesh_mirrored
    layout = None if contour is None else default_layout(config, nd, contour, refinements, mirrored)
    return PhaseFieldProblem(config, layout, terms=terms)


def _fresh(config: Config, terms: Sequence[TermFactory]) -> _Origin:
    """The configured initial state (``initial.shape = "from"``: a run's saved state) and its history row."""
    problem = _problem(config, None, terms)
    C0, multipliers = None, (0.0, 0.0)
    if config.initial.shape == "from":
        C0 = load_state_C(config.initial.from_run, problem)
        multipliers = load_state_multipliers(config.initial.from_run, problem)
    state, stats = SolverState(0.0, problem.initial_state(C0, multipliers)), RunStats()
    snapshot = observe(problem, state.u)
    return _Origin(problem, state, snapshot, stats, [history_row(snapshot, 0.0, 0.0, stats, 0)], 0.0, 0.0)


def _resumed(config: Config, resume: Checkpoint, terms: Sequence[TermFactory]) -> _Origin:
    """The checkpoint's state, targets, counters and history on its mesh."""
    problem = _problem(config, resume, terms)
    problem.target_volume, problem.target_area = resume.target_volume, resume.target_area
    problem.match_symmetry(resume.state.u)
    # a checkpoint of a symmetric run is exactly symmetric (this changes nothing); one written on the whole mesh
    # (e.g. by a version that solved the Stokes model there) is made so in every field, not only C
    s = resume.state
    state = SolverState(s.t, problem.symmetrized(s.u), tuple((t, problem.symmetrized(u)) for t, u in s.previous))
    if problem.staggered:
        problem.hold_potential(state.u)
    snapshot = observe(problem, state.u)
    history = list(resume.history)
    return _Origin(problem, state, snapshot, resume.stats, history, history[-1]["dt_s"], resume.next_dt)


def begin(
    config: Config, resume: Checkpoint | None, began: float, terms: Sequence[TermFactory] = ()
) -> tuple[Integration, Stop | None]:
    """The run at its first state, ready for its first step, and the stop a checkpoint made before it was saved.

    A resumed run that had not stopped (or had failed) first remeshes where the uninterrupted run did: a checkpoint
    is written before its step's remesh. The traction is refreshed before the first step's trial solves use it.

    Args:
        config: validated parameters (SI).
        resume: the checkpoint to continue from, or None for a new run.
        began: ``time.perf_counter()`` when the run started (its wall time counts from there).
        terms: terms of the caller's own (:mod:`electrovesicle.fem.core.selection`).

    Returns:
        The :class:`Integration` and the checkpoint's stop (None: integrate; a failed run is continued).
    """
    origin = _fresh(config, terms) if resume is None else _resumed(config, resume, terms)
    stop = Stop.parse(resume.status) if resume is not None and resume.status else None
    problem, state, stats = origin.problem, origin.state, origin.stats
    remeshed = resume is not None and (stop is None or stop.failed) and needs_remesh(problem, origin.snapshot)
    if remeshed:
        problem, state = move_to_new_mesh(problem, state, origin.snapshot, stats)
    traction = TractionRefresh()
    traction.start(problem, state.u)
    stepper, controller = make_scheme(problem)
    next_dt = origin.next_dt
    if resume is None:
        next_dt = first_step(stepper, state, problem, stats)
    else:
        controller.restore(() if remeshed else resume.controller_memory)
    context = Context(
        config,
        problem,
        state,
        origin.dt,
        stats,
        origin.history,
        next_dt=next_dt,
        resumed=resume is not None,
        solver_reset=stepper.jacobian.invalidate,
        controller_memory=controller.memory,
    )
    run = Integration(context, stepper, controller, traction, origin.snapshot, next_dt, remeshed)
    run.began, run.wall_before = began, stats.wall_time_s
    return run, None if stop is None or stop.failed else stop
