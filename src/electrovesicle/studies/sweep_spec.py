"""Sweep specifications: a base config, fixed overrides and a grid over any config keys, validated up front.

A spec is a TOML file::

    base = "cell-case2"               # a preset, or a config file (path relative to the spec)
    mode = "run"                      # or "ramp", then [ramp] E0 = "0:70e3:10e3"
    [set]
    "mesh.kind" = "uniform"
    "mesh.h" = 1.5e-6
    [grid]
    "field.E0" = [1.0e4, 3.0e4]
    "media.sigma_i" = "0.3:1.2:0.3"   # START:STOP:STEP, STOP included

Keys under ``[set]`` and ``[grid]`` are ``section.key`` config keys (quoted, or as TOML sub-tables). The grid
is the Cartesian product of its axes, in the order written. :func:`load_spec` builds and validates the
configuration of every point before anything runs, so a bad value anywhere is a one-line
:class:`~electrovesicle.model.parameters.ConfigError` naming the key.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..model.config_io import _did_you_mean, config_from_dict, config_to_dict, load_config
from ..model.declare import toml_key
from ..model.parameters import SECTIONS, Config, ConfigError
from .ramp import parse_levels

__all__ = ["MAX_POINTS", "Point", "SweepSpec", "load_spec", "parse_axis", "point_name"]

MAX_POINTS = 10_000
TOP_KEYS = ("base", "mode", "set", "grid", "ramp")
MODES = ("run", "ramp")
MAX_NAME = 200
"""Longest point folder name (bytes); longer names are shortened and keep a hash for uniqueness."""


@dataclass(frozen=True)
class Point:
    """One grid point.

    Attributes:
        name: folder name, ``key=value`` pairs joined by ``__`` (filesystem-safe, deterministic).
        values: the grid values of this point, ``{"section.key": value}`` (SI units).
        config: the validated configuration (for a ramp: the base of the ramp, E0 is set per level).
    """

    name: str
    values: dict[str, Any]
    config: Config


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep.

    Attributes:
        path: the spec file.
        base: the base as written (preset name or config path).
        mode: ``"run"`` (one run per point) or ``"ramp"`` (one field ramp per point).
        fixed: the ``[set]`` overrides, ``{"section.key": value}``.
        grid: the axes, ``{"section.key": [values]}``, expanded.
        levels: the ramp levels in V/m (``mode = "ramp"``), else None.
        points: every point, in grid order (last axis fastest).
        base_config: the base (preset or file), before ``[set]`` (which may be incomplete without the grid).
    """

    path: Path
    base: str
    mode: str
    fixed: dict[str, Any]
    grid: dict[str, list[Any]]
    levels: list[float] | None
    points: list[Point]
    base_config: Config

    def manifest(self) -> dict[str, Any]:
        """What ``sweep.json`` holds: enough to check that a resumed sweep is the same sweep."""
        return {
            "spec": str(self.path),
            "base": self.base,
            "mode": self.mode,
            "set": self.fixed,
            "grid": self.grid,
            "ramp": {"E0_V_per_m": self.levels} if self.levels is not None else None,
            "points": [p.name for p in self.points],
            "base_config": config_to_dict(self.base_config),
        }


def _field(key: str) -> dataclasses.Field[Any] | None:
    section, _, name = key.partition(".")
    cls = SECTIONS.get(section)
    if cls is None:
        return None
    return next((f for f in dataclasses.fields(cls) if toml_key(f) == name), None)


def _check_key(key: str, where: str) -> None:
    section, dot, name = key.partition(".")
    if not dot or not name:
        raise ConfigError(f"{where}: key {key!r} must look like section.key")
    if section not in SECTIONS:
        raise ConfigError(f"{where}: unknown section in {key!r}{_did_you_mean(section, list(SECTIONS))}")
    if _field(key) is None:
        names = [toml_key(f) for f in dataclasses.fields(SECTIONS[section])]
        raise ConfigError(f"{where}: unknown key {key}{_did_you_mean(name, names)}")


def _flatten(table: Any, where: str, prefix: str = "") -> dict[str, Any]:
    """``{"a.b": v}`` and ``{"a": {"b": v}}`` alike become ``{"a.b": v}``."""
    if not isinstance(table, dict):
        raise ConfigError(f"{where} must be a table of section.key = value")
    out: dict[str, Any] = {}
    for key, value in table.items():
        full = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, where, full + "."))
        else:
            out[full] = value
    return out


def _tidy(value: float) -> float:
    """A range value rounded to 12 significant digits (0.1 + 2 * 0.1 -> 0.3)."""
    return float(f"{value:.12g}")


def parse_axis(key: str, value: Any, where: str = "[grid]") -> list[Any]:
    """The values of one grid axis: a non-empty list, or ``"START:STOP:STEP"`` (STOP included).

    Raises:
        ConfigError: an empty list, a malformed range, or more than :data:`MAX_POINTS` values.
    """
    if isinstance(value, list):
        if not value:
            raise ConfigError(f"{where}: {key} is an empty list")
        values = list(value)
    elif isinstance(value, str) and value.count(":") == 2:
        try:
            start, stop, step = (float(part) for part in value.split(":"))
        except ValueError:
            raise ConfigError(f"{where}: {key} = {value!r} must be START:STOP:STEP with numbers") from None
        if not (step > 0 and stop >= start and all(map(math.isfinite, (start, stop, step)))):
            raise ConfigError(f"{where}: {key} = {value!r} needs STEP > 0 and STOP >= START")
        count = int(round((stop - start) / step)) + 1
        if count > MAX_POINTS:
            raise ConfigError(f"{where}: {key} = {value!r} has {count} values; at most {MAX_POINTS}")
        values = [_tidy(start + i * step) for i in range(count)]
    else:
        raise ConfigError(f"{where}: {key} = {value!r} must be a list [a, b, ...] or a string 'START:STOP:STEP'")
    f = _field(key)
    if f is not None and isinstance(f.default, int) and not isinstance(f.default, bool):
        values = [int(v) if isinstance(v, float) and v.is_integer() else v for v in values]
    return values


def _format_value(value: Any) -> str:
    text = f"{value:.12g}" if isinstance(value, float) else str(value)
    return re.sub(r"[^A-Za-z0-9.+\-]", "-", text)


def point_name(values: dict[str, Any]) -> str:
    """Folder name of a point, e.g. ``field.E0=10000__media.sigma_i=0.3`` (``point`` for an empty grid)."""
    if not values:
        return "point"
    name = "__".join(f"{key}={_format_value(value)}" for key, value in values.items())
    if len(name.encode()) > MAX_NAME:
        import hashlib

        digest = hashlib.sha1(name.encode()).hexdigest()[:10]
        name = name.encode()[: MAX_NAME - 12].decode(errors="ignore") + "__" + digest
    return name


def _nested(flat: dict[str, Any]) -> dict[str, dict[str, Any]]:
    data: dict[str, dict[str, Any]] = {}
    for key, value in flat.items():
        section, _, name = key.partition(".")
        data.setdefault(section, {})[name] = value
    return data


def _load_base(base: Any, spec_path: Path) -> Config:
    if not isinstance(base, str) or not base:
        raise ConfigError(f'{spec_path}: base must name a preset or a config file, e.g. base = "cell-case2"')
    if base.endswith(".toml"):
        path = Path(base) if Path(base).is_absolute() else spec_path.parent / base
        return load_config(path)
    return load_config(base)


def _levels(data: dict[str, Any], mode: str, where: str) -> list[float] | None:
    ramp = data.get("ramp")
    if mode == "run":
        if ramp is not None:
            raise ConfigError(f'{where}: [ramp] is only for mode = "ramp"')
        return None
    if not isinstance(ramp, dict) or "E0" not in ramp:
        raise ConfigError(f'{where}: mode = "ramp" needs [ramp] E0 = "START:STOP:STEP" (V/m) or a list')
    unknown = [k for k in ramp if k != "E0"]
    if unknown:
        raise ConfigError(f"{where}: unknown key ramp.{unknown[0]}{_did_you_mean(unknown[0], ['E0'])}")
    value = ramp["E0"]
    if isinstance(value, list) and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        value = ",".join(repr(float(v)) for v in value)
    if not isinstance(value, str):
        raise ConfigError(f"{where}: ramp.E0 = {value!r} must be 'START:STOP:STEP' or a list")
    try:
        return parse_levels(value)
    except ConfigError as err:
        raise ConfigError(f"{where}: ramp.E0: {err}") from None


def load_spec(path: str | Path) -> SweepSpec:
    """Read and fully validate a sweep spec (every point's configuration included).

    Args:
        path: the spec TOML file.

    Returns:
        The :class:`SweepSpec`.

    Raises:
        ConfigError: one line naming the file and the offending key or value; nothing has run or been written.
    """
    spec_path = Path(path)
    if not spec_path.is_file():
        raise ConfigError(f"{spec_path}: no such sweep spec file")
    try:
        data = tomllib.loads(spec_path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{spec_path}: not valid TOML ({err})") from None
    where = str(spec_path)
    for key in data:
        if key not in TOP_KEYS:
            raise ConfigError(f"{where}: unknown key {key!r}{_did_you_mean(key, list(TOP_KEYS))}")
    if "base" not in data:
        raise ConfigError(f'{where}: base is missing; name a preset or a config file, e.g. base = "cell-case2"')
    mode = data.get("mode", "run")
    if mode not in MODES:
        raise ConfigError(f"{where}: mode = {mode!r} is not allowed; allowed: 'run', 'ramp'")
    base_config = _load_base(data["base"], spec_path)
    fixed = _flatten(data.get("set", {}), f"{where}: [set]")
    raw_grid = _flatten(data.get("grid", {}), f"{where}: [grid]")
    for key in fixed:
        _check_key(key, f"{where}: [set]")
    for key in raw_grid:
        _check_key(key, f"{where}: [grid]")
        if key in fixed:
            raise ConfigError(f"{where}: {key} is in both [set] and [grid]")
    levels = _levels(data, mode, where)
    if levels is not None and "field.E0" in {**fixed, **raw_grid}:
        raise ConfigError(f'{where}: field.E0 is set by [ramp] E0 in mode = "ramp"; remove it from [set]/[grid]')
    grid = {key: parse_axis(key, value, f"{where}: [grid]") for key, value in raw_grid.items()}
    count = math.prod(len(v) for v in grid.values())
    if count > MAX_POINTS:
        raise ConfigError(f"{where}: the grid has {count} points; at most {MAX_POINTS}")
    points: list[Point] = []
    names: set[str] = set()
    for combo in itertools.product(*grid.values()):
        values = dict(zip(grid, combo, strict=True))
        name = point_name(values)
        if name in names:
            raise ConfigError(f"{where}: two grid points share the folder name {name!r}; make the values distinct")
        names.add(name)
        source = f"{where} [set] and [grid] point {name}" if values else f"{where} [set]"
        config = config_from_dict(_nested({**fixed, **values}), base=base_config, source=source)
        points.append(Point(name, values, config))
    base_name = str(data["base"])
    return SweepSpec(spec_path, base_name, mode, fixed, grid, levels, points, base_config)
