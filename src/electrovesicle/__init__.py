"""electrovesicle: axisymmetric phase-field simulation of vesicles in electric fields.

Model: "A phase field method for simulating morphological evolution of vesicles in electric
fields" (see docs/model.md). SI units at every public interface.
"""

__version__ = "0.7.0"

from .io.results import RunRecord, load_run  # noqa: E402
from .model.config_io import load_config, load_preset  # noqa: E402
from .model.parameters import Config, ConfigError  # noqa: E402
from .simulation.driver import Result  # noqa: E402
from .simulation.run import run  # noqa: E402
from .studies.diagram import plot_diagram  # noqa: E402
from .studies.sweep import SweepResult, run_sweep  # noqa: E402
from .studies.sweep_spec import load_spec  # noqa: E402

__all__ = [
    "Config",
    "ConfigError",
    "Result",
    "RunRecord",
    "__version__",
    "load_config",
    "load_preset",
    "load_run",
    "load_spec",
    "plot_diagram",
    "run",
    "run_sweep",
    "SweepResult",
]
