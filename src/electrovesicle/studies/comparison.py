"""Markdown comparison tables: our results beside the paper's (energies in eV, shape classes per level)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .targets import EV, Target

__all__ = ["ramp_table", "run_table"]


def _num(value: Any, scale: float = 1.0, digits: int = 4) -> str:
    try:
        x = float(value) * scale
    except (TypeError, ValueError):
        return "-"
    return "-" if math.isnan(x) else f"{x:.{digits}g}"


def _value(summary: dict[str, Any], key: str) -> Any:
    if key.startswith("initial:"):
        return summary.get("_history0", {}).get(key.split(":", 1)[1])
    return summary.get(key)


def _match(ours: str, paper: str | None) -> str:
    if paper is None:
        return "-"
    return "yes" if ours == paper else "no"


def run_table(target: Target, summaries: Sequence[dict[str, Any]]) -> str:
    """Scalars of the first run against the paper, then one row per run."""
    lines: list[str] = []
    if target.scalars:
        lines += ["| quantity | ours | paper | ours / paper |", "|---|---|---|---|"]
        for scalar in target.scalars:
            ours = _value(summaries[0], scalar.key)
            ratio = _num(float(ours) / scalar.paper) if ours is not None and scalar.paper else "-"
            row = f"| {scalar.label} ({scalar.unit}) | {_num(ours, scalar.scale)} | {_num(scalar.paper, scalar.scale)}"
            lines.append(f"{row} | {ratio} |")
        lines.append("")
    head = (
        "| run | shape (ours) | shape (paper) | match | aspect | centroid z (um) | F_bm (eV) | F_fm (eV) | F_dm (eV) "
        "| dp (Pa) | gamma (uN/m) | t (s) | status |"
    )
    lines += [head, "|" + "---|" * 13]
    for variant, s in zip(target.variants, summaries, strict=True):
        ours = str(s.get("shape_class", "-"))
        lines.append(
            f"| {variant.label} | {ours} | {variant.paper_class or '-'} | {_match(ours, variant.paper_class)} "
            f"| {_num(s.get('aspect_ratio'))} | {_num(s.get('centroid_z_m'), 1e6)} "
            f"| {_num(s.get('bending_energy_J'), 1 / EV)} | {_num(s.get('flexoelectric_energy_J'), 1 / EV)} "
            f"| {_num(s.get('membrane_dielectric_energy_J'), 1 / EV)} | {_num(s.get('osmotic_pressure_Pa'))} "
            f"| {_num(s.get('surface_tension_N_per_m'), 1e6)} | {_num(s.get('time'))} | {s.get('status', '-')} |"
        )
    if target.notes:
        lines += ["", f"Paper: {target.notes}"]
    return "\n".join(lines) + "\n"


def ramp_table(
    target: Target, levels: Sequence[float], summaries: Sequence[dict[str, Any]], classes: Sequence[str | None]
) -> str:
    """One row per field level: our shape class beside the paper's, with the shape descriptors."""
    head = (
        "| E0 (kV/m) | shape (ours) | shape (paper) | match | aspect | centroid z (um) | flatness top / bottom "
        "| F_bm (eV) | F_dm (eV) | F_fm (eV) | width min / max (um) | status |"
    )
    lines = [head, "|" + "---|" * 12]
    for E0, s, paper in zip(levels, summaries, classes, strict=False):
        ours = str(s.get("shape_class", "-"))
        lines.append(
            f"| {E0 / 1e3:g} | {ours} | {paper or '-'} | {_match(ours, paper)} | {_num(s.get('aspect_ratio'))} "
            f"| {_num(s.get('centroid_z_m'), 1e6)} | {_num(s.get('flatness_top'), 1, 3)} / "
            f"{_num(s.get('flatness_bottom'), 1, 3)} | {_num(s.get('bending_energy_J'), 1 / EV)} "
            f"| {_num(s.get('membrane_dielectric_energy_J'), 1 / EV)} "
            f"| {_num(s.get('flexoelectric_energy_J'), 1 / EV)} "
            f"| {_num(s.get('interface_width_min_m'), 1e6, 3)} / {_num(s.get('interface_width_max_m'), 1e6, 3)} "
            f"| {s.get('status', '-')} |"
        )
    matched = sum(1 for s, p in zip(summaries, classes, strict=False) if p is not None and s.get("shape_class") == p)
    stated = sum(1 for p in classes[: len(summaries)] if p is not None)
    lines += ["", f"Shape classes matching the paper: {matched} of {stated} stated levels."]
    if target.notes:
        lines.append(f"Paper: {target.notes}")
    return "\n".join(lines) + "\n"
