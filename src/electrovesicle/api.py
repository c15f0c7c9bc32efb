"""The Python entry point: ``electrovesicle.run(config) -> Result``."""

from __future__ import annotations

from pathlib import Path

from .config_io import load_config
from .driver import Result, simulate
from .observers import LogObserver, ProgressBar, SteadyStateStop
from .output import RunFolder, prepare_run_dir
from .parameters import Config

__all__ = ["run"]


def run(
    config: Config | str,
    out: str | Path | None = None,
    progress: bool = False,
    overwrite: bool = False,
) -> Result:
    """Simulate one configuration to equilibrium (or t_end).

    Args:
        config: a :class:`Config`, a preset name or a TOML path.
        out: run folder to write (nothing is written if None).
        progress: show a progress bar.
        overwrite: allow a non-empty ``out``.

    Returns:
        The :class:`Result` (summary, history, final contour and state, stats).
    """
    cfg = load_config(config) if isinstance(config, str | Path) else config
    observers: list[object] = [SteadyStateStop(cfg.time.equilibrium_tol), LogObserver()]
    if progress:
        observers.append(ProgressBar())
    if out is not None:
        prepare_run_dir(Path(out), overwrite=overwrite)
        observers.append(RunFolder(Path(out), cfg.output.every))
    result = simulate(cfg, observers)
    result.run_dir = None if out is None else str(out)
    return result
