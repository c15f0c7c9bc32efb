"""Typed, frozen run parameters in SI units.

Every public interface of electrovesicle takes and returns SI quantities. The dataclasses
below know nothing of meshes or time steps; :mod:`electrovesicle.model.scaling` turns them into the
dimensionless numbers the solver uses. Each field carries metadata (unit, allowed range,
description) from which validation messages and the README's configuration table are made,
so documentation cannot drift from the code.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "Config",
    "Constraints",
    "ConfigError",
    "Field",
    "Geometry",
    "Initial",
    "Media",
    "Membrane",
    "MeshSpec",
    "Output",
    "PhaseField",
    "TimeControl",
    "SECTIONS",
]


MAX_STEP_GROWTH = 2.414
"""Largest step growth factor: variable-step BDF2 is zero-stable only for step ratios below 1 + sqrt(2)
(Grigorieff 1983; Hairer, Norsett & Wanner, Solving ODEs I, III.5)."""
AUTO = "auto"
"""The value of a key the solver chooses itself (``time.dt0``)."""

MAX_ELEMENTS_PER_WIDTH = 2.0
"""mesh.h / phase_field.b may not exceed this (h = 3 b already fails to relax; validation.md)."""


class ConfigError(ValueError):
    """A configuration value is missing, unknown or out of its allowed range."""


def _p(
    default: Any,
    unit: str,
    doc: str,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = True,
    choices: tuple[str, ...] | None = None,
    key: str | None = None,
    auto: bool = False,
) -> Any:
    """Declare a parameter with its unit, allowed range and description (``auto``: "auto" or a number)."""
    meta = {"unit": unit, "doc": doc, "lo": lo, "hi": hi, "lo_open": lo_open, "choices": choices, "auto": auto}
    if key is not None:
        meta["key"] = key
    return field(default=default, metadata=meta)


def toml_key(f: dataclasses.Field[Any]) -> str:
    """The TOML key of a dataclass field (differs from the attribute for Python keywords)."""
    return str(f.metadata.get("key", f.name))


def allowed_range(f: dataclasses.Field[Any]) -> str:
    """Human-readable allowed range of a parameter, e.g. ``(0, inf)`` or ``one of a, b``."""
    m = f.metadata
    if m.get("choices"):
        return "one of " + ", ".join(repr(c) for c in m["choices"])
    numbers = _numeric_range(m)
    return f'"{AUTO}" or {numbers}' if m.get("auto") else numbers


def _numeric_range(m: Any) -> str:
    if m.get("lo") is None and m.get("hi") is None:
        return "any"
    lo = "-inf" if m["lo"] is None else f"{m['lo']:g}"
    hi = "inf" if m["hi"] is None else f"{m['hi']:g}"
    return ("(" if m.get("lo_open", True) else "[") + f"{lo}, {hi}" + (")" if m["hi"] is None else "]")


def _check_field(section: str, obj: Any, f: dataclasses.Field[Any]) -> None:
    value = getattr(obj, f.name)
    name = f"{section}.{toml_key(f)}"
    m = f.metadata
    if m.get("choices"):
        if value not in m["choices"]:
            raise ConfigError(f"{name} = {value!r} is not allowed; allowed: {allowed_range(f)}")
        return
    if m.get("auto"):
        if value == AUTO:
            return
        if isinstance(value, str):
            raise ConfigError(f"{name} = {value!r} is not allowed; allowed: {allowed_range(f)} {m['unit']}")
    elif isinstance(f.default, str) or f.default is None:
        if value is not None and not isinstance(value, str):
            raise ConfigError(f"{name} = {value!r} must be a string")
        return
    if isinstance(f.default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{name} = {value!r} must be true or false")
        return
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{name} = {value!r} must be a number; allowed range {allowed_range(f)}")
    if isinstance(f.default, int) and not isinstance(value, int):
        raise ConfigError(f"{name} = {value!r} must be an integer; allowed range {allowed_range(f)}")
    if not math.isfinite(value):
        raise ConfigError(f"{name} = {value!r} must be finite; allowed range {allowed_range(f)}")
    lo, hi = m.get("lo"), m.get("hi")
    too_low = lo is not None and (value <= lo if m.get("lo_open", True) else value < lo)
    if too_low or (hi is not None and value > hi):
        raise ConfigError(f"{name} = {value!r} is out of range; allowed {allowed_range(f)} {m['unit']}")


class _Section:
    """Mixin: range-check every field after construction."""

    SECTION = ""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            _check_field(self.SECTION, self, f)


@dataclass(frozen=True)
class Geometry(_Section):
    """Vesicle and electrode box (paper §5.1, Fig 2)."""

    SECTION = "geometry"
    R0: float = _p(1.0e-5, "m", "initial vesicle radius (sphere of the same area for spheroids)", lo=0)
    W: float = _p(6.0e-5, "m", "electrode diameter = box width; the domain is r in [0, W/2]", lo=0)
    L: float = _p(6.0e-5, "m", "electrode distance = box height; the domain is z in [-L/2, L/2]", lo=0)


@dataclass(frozen=True)
class Membrane(_Section):
    """Membrane properties (paper Table 1)."""

    SECTION = "membrane"
    d0: float = _p(5.0e-9, "m", "membrane thickness (d and d0 in the paper)", lo=0)
    k: float = _p(1.0e-19, "J", "bending stiffness", lo=0)
    c0: float = _p(-2.4e5, "1/m", "spontaneous curvature (paper's sign convention, H = -1/R)")
    e11: float = _p(1.0e-10, "C/m", "flexoelectric coefficient", lo=0, lo_open=False)
    sigma_m: float = _p(3.0e-7, "S/m", "membrane conductivity", lo=0)
    eps_m: float = _p(4.4e-11, "F/m", "membrane permittivity", lo=0)

    @property
    def capacitance(self) -> float:
        """Membrane capacitance per area Cm = eps_m / d0 (F/m^2), derived, not an input."""
        return self.eps_m / self.d0

    @property
    def conductance(self) -> float:
        """Membrane conductance per area Gm = sigma_m / d0 (S/m^2), derived, not an input."""
        return self.sigma_m / self.d0


@dataclass(frozen=True)
class Media(_Section):
    """Electrolytes inside and outside (paper Table 1)."""

    SECTION = "media"
    sigma_i: float = _p(0.3, "S/m", "inner electrolyte conductivity", lo=0)
    sigma_o: float = _p(1.2, "S/m", "outer electrolyte conductivity", lo=0)
    eps_i: float = _p(6.4e-10, "F/m", "inner electrolyte permittivity", lo=0)
    eps_o: float = _p(6.4e-10, "F/m", "outer electrolyte permittivity", lo=0)


@dataclass(frozen=True)
class Field(_Section):
    """Applied field between the electrodes, E0 = 2 phi0 / L."""

    SECTION = "field"
    E0: float = _p(0.0, "V/m", "applied field strength (peak amplitude for AC)", lo=0, lo_open=False)
    # the Maxwell-stress model and its AC frequency (docs/model.md section 12)
    model: str = _p(
        "paper",
        "-",
        "paper: variation of F_dm, F_fm at fixed phi (paper eqs 20, 23); maxwell: Maxwell-stress traction of a "
        "leaky capacitive membrane (Cm = eps_m/d0, Gm = sigma_m/d0)",
        choices=("paper", "maxwell"),
    )
    frequency: float = _p(
        0.0, "Hz", "AC frequency of the applied field (0 = DC); maxwell model only", lo=0, lo_open=False
    )
    coupling: str = _p(
        "monolithic",
        "-",
        "paper model: phi solved with C in every Newton system (monolithic) or once per accepted step for the new C "
        "and held during the next step (staggered)",
        choices=("monolithic", "staggered"),
    )


@dataclass(frozen=True)
class PhaseField(_Section):
    """Diffuse-interface parameters (paper eqs 12, 30)."""

    SECTION = "phase_field"
    b: float = _p(5.0e-7, "m", "interface width parameter b of C = tanh(d / (sqrt(2) b))", lo=0)
    mobility: float = _p(1.0, "m^3/(J s)", "gradient-flow mobility M in dC/dt = -M dF/dC (paper: 1)", lo=0)


@dataclass(frozen=True)
class MeshSpec(_Section):
    """Structured mesh of Q2 rectangles on the (r, z) half plane."""

    SECTION = "mesh"
    h: float = _p(7.5e-7, "m", "element edge length (0.75 um gives 40 x 80 on the Cell box)", lo=0)
    h_far: float = _p(
        0.0, "m", "graded mesh: largest edge outside the core (0 = uniform mesh of edge h)", lo=0, lo_open=False
    )
    core: float = _p(
        0.0, "m", "graded mesh: half-size of the square r, abs(z) <= core meshed with edge h", lo=0, lo_open=False
    )


@dataclass(frozen=True)
class Initial(_Section):
    """Initial shape."""

    SECTION = "initial"
    shape: str = _p("sphere", "-", "initial shape", choices=("sphere", "prolate", "oblate", "from"))
    z0: float = _p(0.0, "m", "axial offset of the initial shape's centre")
    reduced_volume: float = _p(0.95, "-", "v = 6 sqrt(pi) V / A^1.5 of a spheroid at the sphere's area", lo=0, hi=1.0)
    from_run: str = _p("", "-", "run folder whose final state is the initial state", key="from")


@dataclass(frozen=True)
class Constraints(_Section):
    """How area and volume are held (paper §3.3)."""

    SECTION = "constraints"
    area: str = _p("fixed", "-", "area eq (26) held by gamma, or free", choices=("fixed", "free"))
    volume: str = _p(
        "penalty",
        "-",
        "penalty: paper's rate law eq (38) with restoring penalty c1; fixed: V = V0 exactly; free: dp = 0",
        choices=("penalty", "fixed", "free"),
    )
    tension: float = _p(
        0.0,
        "N/m",
        "fixed surface tension gamma when area = free (0: tension-free, the default)",
        lo=0,
        lo_open=False,
    )  # the small-deformation checks of the maxwell model run at fixed tension
    c1: float = _p(
        1.0e-3,
        "Pa",
        "volume penalty stiffness of eq (38): dV/dt = -M c1 (V - V0) / 4",
        lo=0,
        lo_open=False,
    )


@dataclass(frozen=True)
class TimeControl(_Section):
    """Adaptive BDF time stepping (paper §5.1)."""

    SECTION = "time"
    dt0: float | str = _p(
        AUTO,
        "s",
        "first step; auto: chosen from trial solves so that the first error test passes (controller.initial_step)",
        lo=0,
        auto=True,
    )
    dt_min: float = _p(
        1.0e-8,
        "s",
        "safety floor of the step: a run whose error test fails at every step down to it stops as failed",
        lo=0,
    )
    dt_max: float = _p(100.0, "s", "largest step", lo=0)
    t_end: float = _p(2.0e4, "s", "end time if no stop (equilibrium, steady migration, contact) comes first", lo=0)
    equilibrium_tol: float = _p(1.0e-7, "1/s", "stop when |dF/dt| / |F| falls below this", lo=0)
    multiplier_rate_tol: float = _p(
        0.0,
        "1/s",
        "equilibrium also needs |d(dp)/dt| R0^3/k and |d(gamma)/dt| R0^2/k below this on the same steps (0: off)",
        lo=0,
        lo_open=False,
    )
    migration_tol: float = _p(
        1.0e-2,
        "-",
        "stop a travelling vesicle when shape, energies and speed change by less than this between two "
        "windows of whole elements of centroid displacement lasting half the bending time R0^3/(M k) together",
        lo=0,
    )
    order: int = _p(2, "-", "BDF order (1 or 2)", lo=1, hi=2, lo_open=False)
    rtol: float = _p(
        1.0e-3,
        "-",
        "accept a step if its error estimate (max over vertices of |C error| / max |C|) is at most this",
        lo=0,
    )
    scheme: str = _p(
        "fast",
        "-",
        "fast: one solve per step, predictor (Milne) error estimate, factorization reused across steps; "
        "paper: the paper's dt vs 0.8 dt estimate and step rule, one factorization per solve; reference: "
        "the paper's estimate and rule with full Newton (fresh Jacobian every iteration, UMFPACK)",
        choices=("fast", "paper", "reference"),
    )
    linear_solver: str = _p(
        "auto",
        "-",
        "sparse direct solver of the fast and paper schemes: auto (pardiso if MKL is installed, else umfpack)",
        choices=("auto", "umfpack", "pardiso"),
    )
    grow_below: float = _p(5.0e-4, "-", "paper rule: grow the step if the error is below this", lo=0)
    grow: float = _p(
        1.2, "-", "paper rule: step growth factor (BDF2 is zero-stable below 1 + sqrt 2)", lo=1.0, hi=MAX_STEP_GROWTH
    )
    shrink: float = _p(0.8, "-", "paper rule: step reduction after a rejection (and the comparison step)", lo=0, hi=1.0)
    safety: float = _p(0.9, "-", "fast scheme: next dt = dt * safety * (rtol / error)^(1/(order+1))", lo=0, hi=1.0)
    max_growth: float = _p(
        2.0,
        "-",
        "fast scheme: largest step growth factor per step (BDF2 is zero-stable below 1 + sqrt 2)",
        lo=1.0,
        hi=MAX_STEP_GROWTH,
    )
    step_controller: str = _p(
        "predictive",
        "-",
        "fast scheme: predictive (the smaller of the elementary proposal and Gustafsson's, which also uses the "
        "previous accepted step, as in RADAU5) or elementary",
        choices=("predictive", "elementary"),
    )
    newton_tol: float = _p(
        1.0e-9, "-", "reference and paper schemes: Newton stops when max |update| of C is below", lo=0
    )
    fast_newton_tol: float = _p(
        1.0e-4,
        "-",
        "fast scheme: Newton stops when max |update| of C (or its estimated remainder) is below this "
        "and below 0.1 rtol",
        lo=0,
    )
    newton_max_iter: int = _p(12, "-", "Newton iterations before the step is rejected", lo=1, lo_open=False)


@dataclass(frozen=True)
class Output(_Section):
    """What the run folder receives."""

    SECTION = "output"
    every: int = _p(10, "-", "write fields and a GIF frame every N accepted steps", lo=1, lo_open=False)
    checkpoint_every: int = _p(10, "-", "write a resumable checkpoint every N accepted steps", lo=1, lo_open=False)


SECTIONS: dict[str, type] = {
    "geometry": Geometry,
    "membrane": Membrane,
    "media": Media,
    "field": Field,
    "phase_field": PhaseField,
    "mesh": MeshSpec,
    "initial": Initial,
    "constraints": Constraints,
    "time": TimeControl,
    "output": Output,
}


@dataclass(frozen=True)
class Config:
    """A whole run's parameters; sections as in the TOML file."""

    geometry: Geometry = dataclasses.field(default_factory=Geometry)
    membrane: Membrane = dataclasses.field(default_factory=Membrane)
    media: Media = dataclasses.field(default_factory=Media)
    field: Field = dataclasses.field(default_factory=Field)
    phase_field: PhaseField = dataclasses.field(default_factory=PhaseField)
    mesh: MeshSpec = dataclasses.field(default_factory=MeshSpec)
    initial: Initial = dataclasses.field(default_factory=Initial)
    constraints: Constraints = dataclasses.field(default_factory=Constraints)
    time: TimeControl = dataclasses.field(default_factory=TimeControl)
    output: Output = dataclasses.field(default_factory=Output)

    def __post_init__(self) -> None:
        g, b, h = self.geometry, self.phase_field.b, self.mesh.h
        if b > 0.2 * g.R0:
            raise ConfigError(f"phase_field.b = {b:g} m must be at most 0.2 * geometry.R0 = {0.2 * g.R0:g} m")
        if h > MAX_ELEMENTS_PER_WIDTH * b:
            raise ConfigError(
                f"mesh.h = {h:g} m must be at most {MAX_ELEMENTS_PER_WIDTH:g} * phase_field.b = "
                f"{MAX_ELEMENTS_PER_WIDTH * b:g} m (the interface must span about one element)"
            )
        reach = g.R0 + abs(self.initial.z0) + 4.0 * b
        if g.R0 + 4.0 * b > g.W / 2 or reach > g.L / 2:
            raise ConfigError(
                f"geometry.R0 = {g.R0:g} m plus 4 phase_field.b and |initial.z0| must fit in the box: "
                f"allowed R0 + 4 b <= geometry.W/2 = {g.W / 2:g} m and R0 + 4 b + |z0| <= geometry.L/2 = {g.L / 2:g} m"
            )
        if h > g.W / 4 or h > g.L / 4:
            raise ConfigError(f"mesh.h = {h:g} m must be at most a quarter of geometry.W and geometry.L")
        m, half = self.mesh, min(g.W, g.L) / 2
        if m.h_far > 0.0:
            if not h <= m.h_far <= half / 2:
                raise ConfigError(
                    f"mesh.h_far = {m.h_far:g} m must lie in [mesh.h, min(W, L)/4] = [{h:g}, {half / 2:g}] m"
                )
            if not reach * (1.0 - 1e-9) <= m.core <= half - 4.0 * h:
                raise ConfigError(
                    f"mesh.core = {m.core:g} m must hold the initial vesicle and leave room to grade: allowed "
                    f"[R0 + 4 b + |z0|, min(W, L)/2 - 4 mesh.h] = [{reach:g}, {half - 4.0 * h:g}] m"
                )
        elif m.core > 0.0:
            raise ConfigError(f"mesh.core = {m.core:g} m needs a graded mesh (mesh.h_far > 0); allowed 0 otherwise")
        t = self.time
        if not t.dt_min <= t.dt_max:
            raise ConfigError(f"time.dt_min = {t.dt_min:g} s must not exceed time.dt_max = {t.dt_max:g} s")
        if not isinstance(t.dt0, str) and not t.dt_min <= t.dt0 <= t.dt_max:
            raise ConfigError(
                f"time.dt0 = {t.dt0:g} s must lie in [time.dt_min, time.dt_max] = [{t.dt_min:g}, {t.dt_max:g}] s"
            )
        if t.grow_below > t.rtol:
            raise ConfigError(f"time.grow_below = {t.grow_below:g} must not exceed time.rtol = {t.rtol:g}")
        if self.field.frequency > 0.0 and self.field.model != "maxwell":
            raise ConfigError(
                f"field.frequency = {self.field.frequency:g} Hz needs field.model = 'maxwell'; allowed 0 for 'paper'"
            )
        if self.initial.shape == "from" and not self.initial.from_run:
            raise ConfigError("initial.from must name a run folder when initial.shape = 'from'")

    def replace(self, **sections: Any) -> Config:
        """A copy with whole sections replaced."""
        return dataclasses.replace(self, **sections)
