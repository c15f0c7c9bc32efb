"""One run: the time loop with its stops, the run folder and checkpoints, and resume (``electrovesicle.run``)."""

from __future__ import annotations

from pathlib import Path

from ..fem.mesh import core_edges
from ..io.checkpoint import CHECKPOINT_FILE, Checkpointer, load_checkpoint
from ..io.output import RunFolder, prepare_run_dir
from ..model.config_io import differing_keys, load_config
from ..model.parameters import Config, ConfigError
from ..observe.migration import BoxContactStop, SteadyMigrationStop
from ..observe.observers import (
    CoreWatch,
    InterfaceCollapseStop,
    LogObserver,
    MultiplierRunawayStop,
    ProgressBar,
    ResolutionWatch,
    SteadyStateStop,
)
from ..observe.records import Result
from .driver import simulate

__all__ = ["CONTACT_GAP_PER_B", "run"]

CONTACT_GAP_PER_B = 4.0
"""Contact stop at 4 b from the box: the tanh profile reaches |C| = 0.99 at sqrt(2) atanh(0.99) b = 3.74 b."""


def _check_resumable(out: Path, config: Config) -> None:
    if not (out / CHECKPOINT_FILE).is_file() or not (out / "config.toml").is_file():
        raise ConfigError(f"--resume {out}: no checkpoint there (not a run folder, or not resumable)")
    differing = differing_keys(load_config(out / "config.toml"), config)
    if differing:
        raise ConfigError(
            f"--resume {out}: the config differs from the folder's config.toml in " + ", ".join(differing)
        )


def run(
    config: Config | str,
    out: str | Path | None = None,
    progress: bool = False,
    overwrite: bool = False,
    resume: bool = False,
) -> Result:
    """Simulate one configuration to equilibrium (or t_end).

    Args:
        config: a :class:`Config`, a preset name or a TOML path.
        out: run folder to write (nothing is written if None).
        progress: show a progress bar.
        overwrite: empty a non-empty ``out`` first (otherwise a non-empty folder is an error).
        resume: continue the run in ``out`` from its last checkpoint (same config required).

    Returns:
        The :class:`Result` (summary, history, final contour and state, stats).

    Raises:
        ConfigError: bad input, a non-empty ``out`` without ``overwrite``/``resume``, or a resume whose
            config differs (the message names the differing keys). Nothing is written then.
    """
    cfg = load_config(config) if isinstance(config, str | Path) else config
    geometry = cfg.geometry
    observers: list[object] = [  # contact, collapse and runaway first: never reported converged
        BoxContactStop(geometry.W / 2, geometry.L / 2, CONTACT_GAP_PER_B * cfg.phase_field.b),
        InterfaceCollapseStop(cfg.phase_field.b, cfg.phase_field.min_width),
        MultiplierRunawayStop.from_config(cfg),
        SteadyStateStop.from_config(cfg),
        SteadyMigrationStop.from_config(cfg),
        LogObserver(),
        ResolutionWatch(),
    ]
    if cfg.mesh.kind == "graded":  # graded: warn if the membrane leaves the core of edge h
        core = core_edges(cfg.mesh.h, cfg.mesh.core) * cfg.mesh.h
        observers.insert(1, CoreWatch(core, CONTACT_GAP_PER_B * cfg.phase_field.b))
    if progress:
        observers.append(ProgressBar())
    checkpoint = None
    if out is not None:
        out = Path(out)
        if resume:
            _check_resumable(out, cfg)
            checkpoint = load_checkpoint(out / CHECKPOINT_FILE)
        else:
            prepare_run_dir(out, overwrite=overwrite)
        observers += [RunFolder(out, cfg.output.every), Checkpointer(out, cfg.output.checkpoint_every)]
    elif resume:
        raise ConfigError("--resume needs --out DIR")
    result = simulate(cfg, observers, resume=checkpoint)
    result.run_dir = None if out is None else str(out)
    return result
