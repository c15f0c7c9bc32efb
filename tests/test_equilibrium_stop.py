"""The equilibrium stop: the F_bm rate test, and the optional multiplier-rate test (``time.multiplier_rate_tol``)."""

from __future__ import annotations

import math
from types import SimpleNamespace

from electrovesicle import load_preset
from electrovesicle.model.config_io import apply_overrides
from electrovesicle.observe.observers import SteadyStateStop
from electrovesicle.simulation.run import run

K_BEND, R0 = 1e-19, 1e-5
PRESSURE, TENSION = K_BEND / R0**3, K_BEND / R0**2  # Pa, N/m
TAU = 520.0  # s, the multipliers' relaxation time on Case I (docs/performance.md 0.5)
GAMMA_GAP = 0.02  # gamma(inf) - gamma at t = 0, in k / R0^2
PRESSURE_GAP = 0.03  # Delta p - Delta p(inf) at t = 0, in k / R0^3


def _relaxing(t_end: float, dt: float) -> list[dict[str, float]]:
    """F_bm already steady; Delta p and gamma still relaxing exponentially with time constant TAU."""
    rows = []
    for i in range(int(t_end / dt) + 1):
        decay = math.exp(-i * dt / TAU)
        rows.append(
            {
                "time_s": i * dt,
                "dt_s": dt,
                "bending_energy_J": 1.2e-17,
                "osmotic_pressure_Pa": (-11.3 + PRESSURE_GAP * decay) * PRESSURE,
                "surface_tension_N_per_m": (0.063 - GAMMA_GAP * decay) * TENSION,
            }
        )
    return rows


def _first_stop(stop: SteadyStateStop, rows: list[dict[str, float]]) -> float | None:
    for i in range(len(rows)):
        if stop.handle(SimpleNamespace(history=rows[: i + 1]), None) == "equilibrium":
            return rows[i]["time_s"]
    return None


def test_f_bm_rate_alone_stops_while_the_multipliers_still_move():
    stop = SteadyStateStop(1e-7, 3)
    assert _first_stop(stop, _relaxing(5000.0, 50.0)) == 150.0  # the first three quiet steps


def test_multiplier_rate_test_waits_until_both_multipliers_are_quiet():
    tol, dt = 1e-8, 50.0
    stop = SteadyStateStop(1e-7, 3, tol, PRESSURE, TENSION)
    t_stop = _first_stop(stop, _relaxing(20000.0, dt))
    # a multiplier whose gap to its limit is g e^(-t/TAU) (in its scale) changes by g e^(-t/TAU) (e^(dt/TAU) - 1)
    # over the step ending at t: below tol dt from t_quiet on; Delta p (g = 0.03) is the slower of the two
    slowest_gap = max(PRESSURE_GAP, GAMMA_GAP)
    t_quiet = TAU * math.log(slowest_gap * (math.exp(dt / TAU) - 1.0) / (tol * dt))
    assert t_stop is not None
    assert t_quiet + 2 * dt <= t_stop < t_quiet + 3 * dt  # the third quiet step in a row, on the dt grid
    # at the stop both multipliers are within tol * TAU of their limits (rate = gap / TAU < tol)
    assert slowest_gap * math.exp(-t_stop / TAU) < tol * TAU


def test_from_config_reads_the_tolerance_and_the_bending_scales():
    cfg = apply_overrides(load_preset("cell-case1"), ["time.multiplier_rate_tol=1e-8"])
    stop = SteadyStateStop.from_config(cfg)
    k, radius = cfg.membrane.k, cfg.geometry.R0
    assert stop.tol == cfg.time.equilibrium_tol
    assert stop.multiplier_tol == 1e-8
    assert dict(stop.scales) == {"osmotic_pressure_Pa": k / radius**3, "surface_tension_N_per_m": k / radius**2}
    assert stop.patience == 3
    assert SteadyStateStop.from_config(load_preset("cell-case1")).multiplier_tol == 0.0  # off by default


QUIET_SPHERE = ("mesh.kind=adaptive", "phase_field.b=1e-6", "mesh.h_interface=3.3e-7")
"""A coarse adaptive mesh on which the Case I sphere stays a sphere (aspect 1.00004), so that its multipliers
settle. On the coarse uniform mesh (``conftest.COARSE``) the discretization deforms it (README, "coarse run") and its
multipliers still drift at t = 20000 s on one thread, while on two they settled: the stop then depends on
round-off."""


def test_a_run_with_the_multiplier_test_stops_later_with_quiet_multipliers():
    tol = 1e-7
    base = apply_overrides(load_preset("cell-case1"), list(QUIET_SPHERE))
    plain = run(base)
    strict = run(apply_overrides(base, [f"time.multiplier_rate_tol={tol}"]))
    assert plain.status == strict.status == "equilibrium"
    assert strict.summary["time"] > plain.summary["time"]
    k, radius = base.membrane.k, base.geometry.R0
    for old, new in zip(strict.history[-4:-1], strict.history[-3:], strict=True):
        for key, scale in (("osmotic_pressure_Pa", k / radius**3), ("surface_tension_N_per_m", k / radius**2)):
            assert abs(new[key] - old[key]) < tol * new["dt_s"] * scale
