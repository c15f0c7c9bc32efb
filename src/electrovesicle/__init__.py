"""electrovesicle: axisymmetric phase-field simulation of vesicles in electric fields.

Model: "A phase field method for simulating morphological evolution of vesicles in electric
fields" (see docs/model.md). SI units at every public interface.
"""

from ._version import __version__
from .api import (
    ConvergenceResult,
    FrequencyScan,
    RampResult,
    TargetResult,
    converge,
    frequency_scan,
    load_config,
    load_preset,
    ramp,
    reproduce,
    run,
    with_overrides,
)
from .io.results import RunRecord, load_run
from .model.parameters import Config, ConfigError
from .observe.records import Result
from .studies.diagram import plot_diagram
from .studies.sweep import SweepResult, run_sweep
from .studies.sweep_spec import load_spec

__all__ = [
    "Config",
    "ConfigError",
    "ConvergenceResult",
    "FrequencyScan",
    "RampResult",
    "Result",
    "RunRecord",
    "SweepResult",
    "TargetResult",
    "__version__",
    "converge",
    "frequency_scan",
    "load_config",
    "load_preset",
    "load_run",
    "load_spec",
    "plot_diagram",
    "ramp",
    "reproduce",
    "run",
    "run_sweep",
    "with_overrides",
]
