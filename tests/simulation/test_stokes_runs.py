"""The Stokes model end to end on a coarse drop (R0 = 10 um, b = 1 um, h = b/3; docs/model.md#stokes-model): the
discrete energy law, the conservation of int C, the parasitic currents, the drop's volume, the sign of Taylor's
deformation, the CLI and resume. The b -> 0 values are benchmarks (benchmarks/stokes_drops.py)."""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import read_vtu

import electrovesicle as ev
from electrovesicle.model.config_io import load_config
from electrovesicle.model.dynamics import flow_time

COARSE = {"phase_field.b": 1e-6, "mesh.h_interface": 3.3e-7}
ENERGY_BALANCE = 0.05
"""F's fall against the integrated dissipation (trapezoidal in time), relative: the time discretization's error."""

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def static_drop():
    """The drop preset relaxing for 5 flow times (eta R0 / gamma = 10 us) on the coarse mesh."""
    config = load_config("drop", {**COARSE, "time.t_end": 5.0 * flow_time(load_config("drop", {}))})
    return config, ev.run(config)


def test_the_discrete_energy_never_rises(static_drop):
    """docs/model.md#energy-law: F = gamma A_sym falls on every accepted step (no remesh in this run), and its fall
    is about the dissipation's integral (viscous + Cahn-Hilliard, trapezoidal in time). Tolerance of the rise:
    1e-9 F (round-off of the Newton tolerance; measured rises: none); measured fall / dissipation 1.0037."""
    _, result = static_drop
    h = result.history
    assert not any(row.get("remeshed", 0.0) for row in h)
    F = np.array([row["free_energy_J"] for row in h])
    assert np.all(np.diff(F) <= 1e-9 * F[0])
    t = np.array([row["time_s"] for row in h])
    power = np.array([row["viscous_dissipation_W"] + row["diffusion_dissipation_W"] for row in h])
    dissipated = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))
    print("static drop: energy fall / dissipated", (F[0] - F[-1]) / dissipated)
    assert F[0] - F[-1] == pytest.approx(dissipated, rel=ENERGY_BALANCE)


def test_int_c_is_conserved_and_the_contour_volume_measured(static_drop):
    """Cahn-Hilliard with no-flux walls conserves the volume functional (eq 25) to round-off; the C = 0 contour's
    volume still falls (Yue, Zhou & Feng 2007): measured -2.78 % in 5 flow times at b = 1 um, h = b/3 with the default
    degenerate mobility (l_D = b; docs/decisions.md#cahn-hilliard); bound -4 %."""
    _, result = static_drop
    h = result.history
    functional = np.array([row["volume_functional_m3"] for row in h])
    assert np.max(np.abs(functional / functional[0] - 1.0)) < 1e-10
    contour = np.array([row["volume_m3"] for row in h])
    print("static drop: contour volume change", contour[-1] / contour[0] - 1.0)
    assert 0.96 < contour[-1] / contour[0] < 1.0


def test_parasitic_currents_are_small_against_the_capillary_velocity(static_drop):
    """A static drop's largest speed over 5 flow times, in units of gamma / eta: measured at most 1.33e-4 at b = 1 um,
    h = b/3 (benchmarks/stokes_drops.py parasitic gives it as b falls); bound 3e-4."""
    config, result = static_drop
    capillary = config.constraints.tension / config.media.eta_o
    speeds = np.array([row["max_velocity_m_per_s"] for row in result.history[1:]])
    print("static drop: max speed / capillary", np.max(speeds) / capillary)
    assert 0.0 < np.max(speeds) / capillary < 3e-4
    assert all(math.isfinite(row["drop_velocity_m_per_s"]) for row in result.history)
    assert result.summary["dynamics_kind"] == "stokes"


@pytest.mark.parametrize(("sigma_i", "sign"), [(2.0e-3, 1.0), (0.5e-3, -1.0)])
def test_taylor_drops_deform_prolate_and_oblate(sigma_i, sign):
    """Taylor's discriminating function (observe/taylor.py): sigma_i / sigma_o = 2 gives a prolate drop, 0.5 an
    oblate one (equal permittivities and viscosities, 1.7 kV/cm, Ca_E = 0.2); after 20 us (0.9 relaxation times,
    b = 1 um, h = b/2) the deformation has the sign of Phi and a third of Taylor's |D| = 0.03 at least (measured
    0.0158 and -0.0149; circulation -6.7 and +6.0 mm/s)."""
    sets = {**COARSE, "mesh.h_interface": 5e-7, "media.sigma_i": sigma_i, "time.t_end": 2e-5}
    result = ev.run(load_config("drop-taylor", sets))
    last = result.history[-1]
    D = (last["aspect_ratio"] - 1.0) / (last["aspect_ratio"] + 1.0)
    print("taylor", sigma_i, "D", D, "circulation", last["interface_circulation_m_per_s"])
    assert sign * D > 0.01
    # the surface flows from the equator to the poles when sigma_i > sigma_o (Taylor's U < 0), and back otherwise
    assert -sign * last["interface_circulation_m_per_s"] > 0.0


def test_a_heavy_drop_sediments_near_the_sharp_drops_speed_in_the_box():
    """drop-sediment, eta_i = eta_o: the inner fluid's mean velocity after one step of 1e-3 flow times against the
    sharp spherical drop in the same closed box (fem/sharp/stokes_drop.py, U = 0.448 U_HR). Measured at b = 1 um,
    h = b/3: 0.945 of the sharp speed (the diffuse drop is slower at b / R0 = 0.1; its b -> 0 limit, 0.08 % from the
    sharp one, is in benchmarks/stokes_drops.py); bounds 0.8 and 1."""
    from electrovesicle.fem.sharp.stokes_drop import terminal_velocity

    base = load_config("drop-sediment", {})
    tau = flow_time(base)
    config = load_config("drop-sediment", {**COARSE, "time.dt0": 1e-3 * tau, "time.t_end": 1e-3 * tau})
    g, m = config.geometry, config.media
    sharp = terminal_velocity(g.R0, g.W, g.L, m.eta_i, m.eta_o, (m.rho_i - m.rho_o) * config.dynamics.gravity)
    velocity = ev.run(config).history[-1]["drop_velocity_m_per_s"]
    print("sediment: U / U_sharp", velocity / sharp.velocity)
    assert sharp.velocity < 0.0 and 0.8 < velocity / sharp.velocity < 1.0


def _cli(out: Path, *extra: str) -> list[str]:
    sets = {**COARSE, "mesh.h_interface": 5e-7, "output.checkpoint_every": 1, "time.dt0": 2e-7, "time.t_end": 2e-6}
    args = [arg for key, value in sets.items() for arg in ("--set", f"{key}={value}")]
    return [sys.executable, "-m", "electrovesicle", "run", "drop", *args, "--no-progress", "--out", str(out), *extra]


def _rows(out: Path) -> list[dict[str, str]]:
    path = out / "history.csv"
    if not path.is_file():
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def test_the_cli_runs_a_drop_and_a_killed_run_resumes_to_the_same_history(tmp_path):
    """`electrovesicle run drop` end to end, SIGKILLed after its third row and resumed with --resume: the same
    history (times, F, the largest speed) as an uninterrupted run, the run folder's VTK fields with u and p."""
    reference = tmp_path / "reference"
    subprocess.run(_cli(reference), check=True, capture_output=True)
    out = tmp_path / "run"
    proc = subprocess.Popen(_cli(out), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None and len(_rows(out)) < 3:
        time.sleep(0.002)
    assert proc.poll() is None, "the run ended before the kill"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert len(_rows(out)) < len(_rows(reference))
    resumed = subprocess.run(_cli(out, "--resume"), capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    got, want = _rows(out), _rows(reference)
    assert [r["time_s"] for r in got] == [r["time_s"] for r in want]
    for key in ("free_energy_J", "max_velocity_m_per_s", "drop_velocity_m_per_s"):
        np.testing.assert_allclose([float(r[key]) for r in got], [float(r[key]) for r in want], rtol=1e-8)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dynamics_kind"] == "stokes" and summary["status"] == "reached t_end"
    assert {("PointData", "u_m_per_s"), ("PointData", "p_Pa")} <= set(
        read_vtu(sorted((out / "fields").rglob("*.vtu"))[-1])
    )


def test_a_deformed_drop_relaxes_in_seconds_near_lambs_time():
    """Physical time: a prolate drop (v = 0.995, aspect 1.149) relaxes to the sphere with the e-folding time of
    aspect - 1 near the l = 2 mode's eta_o R0 (2 lam + 3)(19 lam + 16) / (40 gamma (1 + lam)) = 21.9 us (lam = 1,
    observe/taylor.py:relaxation_time). Measured in the Cell box at b = 1 um, h = b/3, fitted to 60 us: 1.23 of
    it; the walls slow it (benchmarks/stokes_drops.py relaxation, h = b/6: 1.280, 1.149, 1.130 in boxes of 60, 120,
    240 um at b = 1 um; in the 120 um box 1.106 and 1.069 at b = 0.75 and 0.5 um, limit 1.03 +- 0.22). Bounds: 1.1
    and 1.5, which a wrong time unit (a factor 2, or eta_i for eta_o) leaves."""
    from electrovesicle.observe.taylor import relaxation_time

    sets = {**COARSE, "initial.shape": "prolate", "initial.reduced_volume": 0.995, "time.t_end": 6e-5}
    config = load_config("drop", sets)
    h = ev.run(config).history
    tau = relaxation_time(config.geometry.R0, config.constraints.tension, config.media.eta_o, 1.0)
    t = np.array([row["time_s"] for row in h])
    deformation = np.array([row["aspect_ratio"] - 1.0 for row in h])
    used = (t > 0.5 * tau) & (deformation > 1e-4)
    decay = -1.0 / np.polyfit(t[used], np.log(deformation[used]), 1)[0]
    assert 1.1 < decay / tau < 1.5
    F = np.array([row["free_energy_J"] for row in h])
    assert np.all(np.diff(F) <= 1e-9 * F[0])  # the energy law in a relaxation (docs/model.md#energy-law)
    power = np.array([row["viscous_dissipation_W"] + row["diffusion_dissipation_W"] for row in h])
    dissipated = np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))
    print("relaxation: decay / tau", decay / tau, "energy fall / dissipated", (F[0] - F[-1]) / dissipated[-1])
    assert F[0] - F[-1] == pytest.approx(dissipated[-1], rel=ENERGY_BALANCE)
