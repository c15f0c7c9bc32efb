"""Every preset runs with its own defaults (mesh, step control, solver), only the end time shortened.

The check is a documented stop, ``reached t_end`` at t = 1 s, not a step count: the number of steps depends on
the first step and the step controller, which may change without changing what the preset promises.
Since 0.9 the defaults are the adaptive mesh (h_interface = b/4 = 0.125 um within 3 b of the membrane). On the
paper mesh (2026-12-15, t_end = 1 s, shared machine): cell 1.8 s wall, cell-case1 1.3 s, cell-case2 2.2 s
(3200 elements), vesicle 44 s (21 632 elements, 6 steps); cell-case3 stopped as ``failed: step below dt_min``
after 13 s with 0.7's stepping and reached t_end in 23 steps from a first step of 1.0 ms (17-19 s wall).
"""

from __future__ import annotations

import pytest

from electrovesicle import load_preset, run
from electrovesicle.model.config_io import apply_overrides
from electrovesicle.model.presets import PRESETS

T_END = 1.0
FAST = ("cell", "cell-case1", "cell-case2")


def _run_preset(name: str):
    result = run(apply_overrides(load_preset(name), [f"time.t_end={T_END}"]))
    assert result.status == "reached t_end", (name, result.status)
    assert result.history[-1]["time_s"] == pytest.approx(T_END, rel=1e-12)
    return result


def test_every_preset_is_covered():
    assert set(PRESETS) == {*FAST, "cell-case3", "vesicle"}


@pytest.mark.parametrize("name", FAST)
def test_cell_presets_run_with_their_defaults(name):
    _run_preset(name)


@pytest.mark.slow
def test_vesicle_preset_runs_with_its_defaults():
    result = _run_preset("vesicle")
    assert result.summary["mesh_kind"] == "adaptive" and result.summary["h_interface_m"] == pytest.approx(1.25e-7)


@pytest.mark.slow
def test_case3_preset_runs_with_its_defaults():
    """Failed with 0.7's dt0 = 40 s, dt_min = 0.1 s ('failed: step below dt_min'); the automatic first step
    starts it (2026-12-15: first step 1.0 ms, 23 steps, no rejection, 17-19 s wall)."""
    _run_preset("cell-case3")
