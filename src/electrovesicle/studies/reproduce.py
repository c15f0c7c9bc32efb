"""``electrovesicle reproduce TARGET``: run a paper figure and write its comparison table.

Each target runs twice: on the paper's mesh (its setup; ``DIR/<target>/ramp`` or ``runs/``) and on the
converged adaptive mesh (``DIR/<target>/converged/``; ``mesh = "paper"`` or ``"converged"`` runs one of them).
It writes ``<target>.png`` (the final C = 0 contours of both per level or run, overlaid), ``<target>_maps.png``
and ``<target>_maps_converged.png`` (C maps, C = +1 red, C = -1 blue, and phi maps) and ``comparison.md``
(the paper / ours on the paper's mesh / ours converged, each mesh named, and the wall time). ``all`` runs
every target and writes ``DIR/comparison.md`` (every table) and ``DIR/timings.json``.
A target whose ``comparison.md`` exists is skipped on ``resume``; an interrupted one continues from its
checkpoints. The paper's values and classes live in :mod:`electrovesicle.studies.targets`. ``model = "maxwell"``
reruns the same setups with ``field.model = "maxwell"`` (the cross-model comparison; e11 then acts through the
membrane's flexoelectric stress, docs/model.md §12.9, and F_dm, F_fm, F_de read 0).
"""

from __future__ import annotations

import logging
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..io.montage import save_contour_overlay, save_montage
from ..io.output import atomic_write_text, prepare_run_dir, write_json_atomic
from ..io.results import load_run
from ..model.config_io import apply_overrides
from ..model.parameters import Config, ConfigError
from ..model.presets import PRESETS
from ..observe.observers import COLLAPSE_REASON
from ..simulation.run import run
from .comparison import COLUMNS, ramp_table, run_table
from .ramp import NOT_RUN, run_ramp
from .targets import (
    CONVERGED_DROPS,
    CONVERGED_SETUP,
    PAPER_SETUP,
    QUICK_CONVERGED,
    QUICK_MESH_STUDY,
    QUICK_OVERRIDES,
    TARGETS,
    Target,
)

__all__ = ["MESH_CHOICES", "TargetResult", "reproduce", "target_names"]

log = logging.getLogger(__name__)


@dataclass
class TargetResult:
    name: str
    wall_time_s: float
    table: str  # markdown
    folder: Path
    failed: bool


def target_names() -> list[str]:
    """Valid TARGET arguments."""
    return [*TARGETS, "all"]


MESH_CHOICES = ("both", "paper", "converged")
"""``mesh`` of :func:`reproduce`: both columns, or only the paper's mesh, or only the converged adaptive mesh."""


@dataclass
class _Column:
    """One mesh column of a target: the summaries and folders of its runs (one per level or variant)."""

    summaries: list[dict[str, Any]]
    folders: list[Path]
    failed: bool
    solver_wall_s: float


def _config(
    target: Target,
    overrides: tuple[str, ...],
    quick: bool,
    model: str,
    quick_mesh: str | None = None,
    converged: bool = False,
) -> Config:
    """The target's config on the paper's setup, or (``converged``) on the adaptive mesh: every mesh key, the volume
    and area densities and the pinned first and smallest steps dropped, then :data:`CONVERGED_SETUP` added, so the
    converged column is the package's defaults with the leak-free densities."""
    extra = [*QUICK_OVERRIDES, *target.quick_overrides] if quick else []
    if quick_mesh is not None:
        extra.append(quick_mesh)
    settings = [*PAPER_SETUP, *target.overrides, *overrides, *extra, f"field.model={model}"]
    if converged:
        settings = [s for s in settings if not s.startswith(CONVERGED_DROPS)]
        settings += [*CONVERGED_SETUP, *(QUICK_CONVERGED if quick else ())]
    return apply_overrides(PRESETS[target.preset], settings)


def _slug(label: str) -> str:
    keep = "".join(ch if ch.isalnum() or ch in ".-" else "_" for ch in label)
    return "_".join(part for part in keep.split("_") if part)


def _run_once(config: Config, folder: Path, resume: bool, progress: bool) -> dict[str, Any]:
    record = load_run(folder) if folder.is_dir() else None
    if resume and record is not None and record.complete and record.status == "finished" and record.summary:
        return {**record.summary, "_history0": record.history[0] if record.history else {}}
    started = resume and folder.is_dir() and (folder / "checkpoint.h5").is_file()
    result = run(config, out=folder, progress=progress, resume=started, overwrite=folder.is_dir() and not started)
    return {**result.summary, "_history0": result.history[0] if result.history else {}}


def _solver_wall(summaries: list[dict[str, Any]]) -> float:
    """The runs' own solver wall time, s, summed (each carried over its resumes)."""
    return sum(float(s.get("wall_time_s", 0.0)) for s in summaries)


def _ramp_column(
    target: Target,
    levels: list[float],
    out: Path,
    quick: bool,
    resume: bool,
    progress: bool,
    model: str,
    converged: bool,
) -> _Column:
    ramp_out = out / "ramp"
    config = _config(target, (), quick, model, converged=converged)
    ramp_resume = resume and (ramp_out / "ramp.json").is_file()
    result = run_ramp(config, levels, ramp_out, resume=ramp_resume, overwrite=not ramp_resume, progress=progress)
    summaries = result.summaries + [{"status": NOT_RUN} for _ in result.not_run]
    return _Column(summaries, result.run_dirs, result.failed, _solver_wall(result.summaries))


def _run_column(
    target: Target, out: Path, quick: bool, resume: bool, progress: bool, model: str, converged: bool
) -> _Column:
    summaries, folders = [], []
    for i, variant in enumerate(target.variants):
        quick_mesh = QUICK_MESH_STUDY[i] if quick and target.name == "mesh-study" else None
        overrides = () if quick_mesh is not None else variant.overrides
        folder = out / "runs" / _slug(variant.label)
        config = _config(target, overrides, quick, model, quick_mesh, converged=converged)
        summaries.append(_run_once(config, folder, resume, progress))
        folders.append(folder)
    failed = any(str(s.get("status", "")).startswith("failed") for s in summaries)
    return _Column(summaries, folders, failed, _solver_wall(summaries))


def _columns_of(target: Target, mesh: str) -> tuple[bool, bool]:
    """Whether the paper-mesh and the converged column run (the mesh study is a study of the paper's meshes)."""
    return mesh in ("both", "paper"), mesh in ("both", "converged") and target.name != "mesh-study"


def _reproduce_target(
    target: Target, out: Path, quick: bool, resume: bool, progress: bool, model: str, mesh: str = "both"
) -> tuple[str, bool, float]:
    """Run one target on the paper's mesh and/or converged; return its table, whether a run failed, and the runs'
    summed solver wall time (s).

    The paper-mesh runs live in ``out`` (``ramp/`` or ``runs/``), the converged ones in ``out/converged``. The
    solver wall time is each run's own ``wall_time_s``, which a resumed run carries over from its checkpoint, so
    for a target continued over several invocations it is the total, not this invocation's.
    """
    want = _columns_of(target, mesh)
    places = (out, out / "converged")
    if target.kind == "ramp":
        levels = [target.levels[0], target.levels[-1]] if quick else list(target.levels)
        classes = [target.level_classes[0], target.level_classes[-1]] if quick else list(target.level_classes)
        columns = [
            _ramp_column(target, levels, place, quick, resume, progress, model, converged) if run_it else None
            for place, run_it, converged in zip(places, want, (False, True), strict=True)
        ]
        labels = [f"{E0 / 1e3:g} kV/m" for E0 in levels]
        paper, converged = (c.summaries if c else None for c in columns)
        table = ramp_table(target, levels, paper, classes, converged)
    else:
        columns = [
            _run_column(target, place, quick, resume, progress, model, converged) if run_it else None
            for place, run_it, converged in zip(places, want, (False, True), strict=True)
        ]
        labels = [variant.label for variant in target.variants]
        table = run_table(target, *(c.summaries if c else None for c in columns))
    _figures(target, out, labels, columns)
    failed = any(c.failed for c in columns if c is not None)
    return table, failed, sum(c.solver_wall_s for c in columns if c is not None)


def _panel_shape(column: _Column | None, k: int) -> str:
    """A run's class for a figure title, marked when its profile collapsed ("-": not run)."""
    if column is None or k >= len(column.summaries) or "shape_class" not in column.summaries[k]:
        return "-"
    summary = column.summaries[k]
    collapsed = str(summary.get("status", "")).startswith(COLLAPSE_REASON)
    return f"{summary['shape_class']}{' (collapsed)' if collapsed else ''}"


def _figures(target: Target, out: Path, labels: list[str], columns: list[_Column | None]) -> None:
    """``<target>.png``: the C = 0 contours of both columns per level or run; ``<target>_maps*.png``: C and phi maps;
    ``<target>_histories.png``: the paper's panels (b)-(g) of the first run on the paper mesh."""
    folders: list[list[Path | None]] = [list(c.folders) if c else [] for c in columns]
    titles = [f"{label}: {' / '.join(_panel_shape(c, k) for c in columns)}" for k, label in enumerate(labels)]
    save_contour_overlay(folders, COLUMNS, titles, out / f"{target.name}.png")
    for column, suffix in zip(columns, ("", "_converged"), strict=True):
        if column is not None and column.folders:
            save_montage(column.folders, labels[: len(column.folders)], out / f"{target.name}_maps{suffix}.png")
    histories = folders[0][0] / "figures" / "histories.png" if folders[0] and folders[0][0] else None
    if target.kind == "run" and histories is not None and histories.is_file():
        shutil.copyfile(histories, out / f"{target.name}_histories.png")


def reproduce(
    name: str,
    out: str | Path,
    quick: bool = False,
    overwrite: bool = False,
    resume: bool = False,
    progress: bool = False,
    model: str = "paper",
    mesh: str = "both",
) -> list[TargetResult]:
    """Run one target (or ``all``) into ``out`` and write the comparison tables.

    Args:
        model: ``field.model`` of every run ("paper" or "maxwell").
        mesh: "both" (the paper's mesh and the converged adaptive mesh), "paper" or "converged".

    Raises:
        ConfigError: unknown target, model or mesh, or a non-empty ``out`` without ``overwrite``/``resume``.
    """
    if name not in target_names():
        raise ConfigError(f"reproduce: unknown target {name!r}; allowed: {', '.join(target_names())}")
    if model not in ("paper", "maxwell"):
        raise ConfigError(f"reproduce: model = {model!r}; allowed: paper, maxwell")
    if mesh not in MESH_CHOICES:
        raise ConfigError(f"reproduce: mesh = {mesh!r}; allowed: {', '.join(MESH_CHOICES)}")
    if overwrite and resume:
        raise ConfigError("--resume and --overwrite exclude each other")
    out = Path(out)
    if not resume:
        prepare_run_dir(out, overwrite=overwrite)
    out.mkdir(parents=True, exist_ok=True)
    names = list(TARGETS) if name == "all" else [name]
    results = []
    for target_name in names:
        target, folder = TARGETS[target_name], out / target_name
        table_path = folder / "comparison.md"
        if resume and table_path.is_file():
            text = table_path.read_text()
            results.append(TargetResult(target_name, _wall_from(text), text, folder, "FAILED" in text))
            continue
        folder.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        table, failed, solver_wall = _reproduce_target(target, folder, quick, resume, progress, model, mesh)
        wall = time.perf_counter() - start
        mode = "quick (coarse meshes, 20 s of flow per run)" if quick else "full resolution"
        mode += f", meshes: {mesh}"
        if model != "paper":
            mode += f", field.model = {model}"
        text = f"## {target.name}: {target.title}\n\n{table}\nWall time: {wall:.0f} s ({mode}).\n"
        if resume and solver_wall > wall:  # runs continued from checkpoints of earlier invocations
            text += f"Resumed: the runs' solver wall time over every invocation is {solver_wall:.0f} s.\n"
            wall = float(round(solver_wall))  # as _wall_from reads it back: every invocation reports the same
        if failed:
            text += "\n**FAILED**: at least one run stopped with a failure (see its summary.json).\n"
        atomic_write_text(table_path, text)
        results.append(TargetResult(target_name, wall, text, folder, failed))
        log.info("%s done in %.0f s", target_name, wall)
    if name == "all":
        index = "# Reproduction of the paper's results\n\n" + "\n".join(r.table for r in results)
        atomic_write_text(out / "comparison.md", index)
        write_json_atomic(out / "timings.json", {r.name: round(r.wall_time_s, 1) for r in results})
    return results


def _wall_from(text: str) -> float:
    """A table's wall time: the runs' total over every invocation if it was resumed, else the invocation's."""
    wall = float("nan")
    for line in text.splitlines():
        if line.startswith("Wall time:"):
            wall = float(line.split()[2])
        elif line.startswith("Resumed:"):
            return float(line.rstrip(".").split()[-2])
    return wall
