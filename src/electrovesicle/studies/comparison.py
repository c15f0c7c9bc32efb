"""Markdown comparison tables: the paper's results beside ours on the paper's mesh and ours converged.

Every table has the three columns of a reproduction: what the paper reports, our run on the paper's mesh (its
setup), and our run on the converged adaptive mesh (``targets.CONVERGED_SETUP``). A column that was not run reads
"-". Below the main table a details table gives every descriptor of each of our runs, one row per run and mesh.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .targets import EV, Target

__all__ = ["COLUMNS", "ramp_table", "resolution_line", "run_table"]

COLUMNS = ("paper mesh", "converged")
"""Our two columns, in table order."""

Summaries = Sequence[dict[str, Any]]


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
    if paper is None or ours == "-":
        return "-"
    return "yes" if ours == paper else "no"


def _shape(summaries: Summaries | None, i: int) -> str:
    if summaries is None or i >= len(summaries):
        return "-"
    return str(summaries[i].get("shape_class", "-"))


def _get(summaries: Summaries | None, i: int) -> dict[str, Any]:
    return summaries[i] if summaries is not None and i < len(summaries) else {}


def _relative_difference(a: Any, b: Any) -> str:
    try:
        x, y = float(a), float(b)
    except (TypeError, ValueError):
        return "-"
    return "-" if not (math.isfinite(x) and math.isfinite(y)) or y == 0 else f"{(x / y - 1) * 100:+.2f} %"


def resolution_line(name: str, summaries: Summaries | None) -> str:
    """One line naming a column's mesh: kind, h at the membrane, b, elements (of the first run), remeshes."""
    if not summaries:
        return f"- {name}: not run."
    s = summaries[0]
    ran = [x for x in summaries if "elements" in x]  # a ramp's levels after its end were not run
    remeshes = sum(int(x.get("remeshes", 0) or 0) for x in ran)
    return (
        f"- {name}: {s.get('mesh_kind', '-')} mesh, h at the membrane {_num(s.get('h_interface_m'), 1e6, 3)} um, "
        f"b = {_num(s.get('phase_field_b_m'), 1e6, 3)} um, {s.get('elements', '-')} elements, "
        f"{remeshes} remeshes over {len(ran)} run(s)."
    )


def _details(labels: Sequence[str], columns: Sequence[Summaries | None]) -> list[str]:
    """Every descriptor of our runs: one row per run and mesh column."""
    head = (
        "| run | mesh | shape | aspect | centroid z (um) | flatness top / bottom | F_bm (eV) | F_fm (eV) "
        "| F_dm (eV) | dp (Pa) | gamma (uN/m) | width min / max (um) | t (s) | status |"
    )
    lines = [head, "|" + "---|" * 14]
    for i, label in enumerate(labels):
        for name, summaries in zip(COLUMNS, columns, strict=True):
            if summaries is None or i >= len(summaries):
                continue
            s = summaries[i]
            lines.append(
                f"| {label} | {name} | {s.get('shape_class', '-')} | {_num(s.get('aspect_ratio'))} "
                f"| {_num(s.get('centroid_z_m'), 1e6)} "
                f"| {_num(s.get('flatness_top'), 1, 3)} / {_num(s.get('flatness_bottom'), 1, 3)} "
                f"| {_num(s.get('bending_energy_J'), 1 / EV)} | {_num(s.get('flexoelectric_energy_J'), 1 / EV)} "
                f"| {_num(s.get('membrane_dielectric_energy_J'), 1 / EV)} | {_num(s.get('osmotic_pressure_Pa'))} "
                f"| {_num(s.get('surface_tension_N_per_m'), 1e6)} "
                f"| {_num(s.get('interface_width_min_m'), 1e6, 3)} / {_num(s.get('interface_width_max_m'), 1e6, 3)} "
                f"| {_num(s.get('time'))} | {s.get('status', '-')} |"
            )
    return lines if len(lines) > 2 else []


def _shapes(labels: Sequence[str], paper: Sequence[str | None], columns: Sequence[Summaries | None]) -> list[str]:
    """The main table: the paper's class, ours on either mesh, and the aspect ratios with their difference."""
    head = (
        "| run | shape: paper | shape: paper mesh | shape: converged | match | aspect: paper mesh "
        "| aspect: converged | converged / paper mesh |"
    )
    lines = [head, "|" + "---|" * 8]
    for i, (label, stated) in enumerate(zip(labels, paper, strict=True)):
        ours = [_shape(c, i) for c in columns]
        aspects = [_get(c, i).get("aspect_ratio") for c in columns]
        lines.append(
            f"| {label} | {stated or '-'} | {ours[0]} | {ours[1]} "
            f"| {' / '.join(_match(o, stated) for o in ours)} | {_num(aspects[0])} | {_num(aspects[1])} "
            f"| {_relative_difference(aspects[1], aspects[0])} |"
        )
    return lines


def _matched(paper: Sequence[str | None], summaries: Summaries | None) -> str:
    if summaries is None:
        return "-"
    return str(sum(1 for i, p in enumerate(paper) if p is not None and _shape(summaries, i) == p))


def run_table(target: Target, summaries: Summaries | None, converged: Summaries | None = None) -> str:
    """The paper's scalars beside ours on both meshes, then the shape of every run, then every descriptor."""
    columns = (summaries, converged)
    lines: list[str] = []
    if target.scalars:
        lines += [
            "| quantity | paper | paper mesh | converged | paper mesh / paper | converged / paper |",
            "|---|---|---|---|---|---|",
        ]
        for scalar in target.scalars:
            ours = [_value(_get(c, 0), scalar.key) for c in columns]
            ratios = [_num(float(v) / scalar.paper) if v is not None and scalar.paper else "-" for v in ours]
            lines.append(
                f"| {scalar.label} ({scalar.unit}) | {_num(scalar.paper, scalar.scale)} "
                f"| {_num(ours[0], scalar.scale)} | {_num(ours[1], scalar.scale)} | {ratios[0]} | {ratios[1]} |"
            )
        lines.append("")
    labels = [variant.label for variant in target.variants]
    lines += _shapes(labels, [variant.paper_class for variant in target.variants], columns)
    lines += ["", *_details(labels, columns)]
    lines += ["", "Resolution:", *(resolution_line(n, c) for n, c in zip(COLUMNS, columns, strict=True))]
    if target.notes:
        lines += ["", f"Paper: {target.notes}"]
    return "\n".join(lines) + "\n"


def ramp_table(
    target: Target,
    levels: Sequence[float],
    summaries: Summaries | None,
    classes: Sequence[str | None],
    converged: Summaries | None = None,
) -> str:
    """One row per field level: the paper's shape class beside ours on both meshes, then every descriptor."""
    columns = (summaries, converged)
    labels = [f"{E0 / 1e3:g} kV/m" for E0 in levels]
    lines = _shapes(labels, list(classes[: len(levels)]), columns)
    stated = sum(1 for p in classes[: len(levels)] if p is not None)
    matched = " / ".join(_matched(classes, c) for c in columns)
    lines += ["", f"Shape classes matching the paper (paper mesh / converged): {matched} of {stated} stated levels."]
    lines += ["", *_details(labels, columns)]
    lines += ["", "Resolution:", *(resolution_line(n, c) for n, c in zip(COLUMNS, columns, strict=True))]
    if target.notes:
        lines.append(f"\nPaper: {target.notes}")
    return "\n".join(lines) + "\n"
