"""gfimu_design: requirements for gyro-free (accelerometer-only) inertial measurement units.

The few functions a notebook needs, importable from here (loaded on first use, so that
``import gfimu_design`` stays light)::

    import gfimu_design as g
    g.omega_minmin(1e-4, lever_arm=0.1)                         # (6), Table 1, rad/s
    g.accel_error_budget(omega_min=31.4, rate_error=8.7e-3, lever_arm=0.01)   # (7)
    g.installation_coefficients(g.MotionEnvelope(9.81, 32.0), 0.01)           # (10)
    points = g.design_points({"lever_arm": "5 mm:200 mm:40:log", "rate_error": "1 deg/s"},
                             axes_allowed=True)                  # fields as people type them
    table = g.allocate(points)                                   # one row per design point
    g.verify(g.design_points({}))                                # proof by simulation
    g.sweep(lever_arm="5 mm:200 mm:40:log", rate_error="1 dps")  # or fields, with units
    g.requirements(lever_arm="25 mm", rate_error="2 dps")       # one point, complete sheet
    g.parts(lever_arm="150 mm", specific_force="5 g")            # catalogue parts checked
    g.choose(rate_error="10 dps", housing="100 mm cube")         # designs a buyer can order

Everything else lives in the layers, each importing only those listed before it:
:mod:`.physics` (the paper's relations, SI floats), :mod:`.derivation` (design points,
tolerances, allocation, sweeps), :mod:`.simulation` (proof by simulation),
:mod:`.execution` (local processes or Dask), :mod:`.io` (units, fields, files, column
names), :mod:`.reporting` (studies, HTML reports, plots), :mod:`.cli` (the command);
``docs/architecture.md`` draws the map.
"""

import importlib
from typing import TYPE_CHECKING

from .version import __version__

if TYPE_CHECKING:  # what an IDE and a type checker see; at run time each loads on first use
    from .derivation.allocation import allocate as allocate
    from .derivation.design_points import DesignGrid as DesignGrid
    from .derivation.design_points import Designs as Designs
    from .derivation.lever_arm_allocation import allocate_lever_arm as allocate_lever_arm
    from .derivation.tolerances import LeverArmDesign as LeverArmDesign
    from .derivation.tolerances import Tolerance as Tolerance
    from .errors import InputError as InputError
    from .execution.executors import DaskExecutor as DaskExecutor
    from .execution.executors import Executor as Executor
    from .execution.executors import LocalExecutor as LocalExecutor
    from .io.array_files import load_array as load_array
    from .io.design_input import designs as design_points  # noqa: F401 - re-exported
    from .io.study_files import load_study as load_study
    from .physics.accuracy import accel_error_budget as accel_error_budget
    from .physics.accuracy import omega_minmin as omega_minmin
    from .physics.accuracy import optimal_rate_error as optimal_rate_error
    from .physics.accuracy import region_lower_boundary as region_lower_boundary
    from .physics.array import AccelerometerArray as AccelerometerArray
    from .physics.builtin_layouts import layout as layout
    from .physics.envelope import MotionEnvelope as MotionEnvelope
    from .physics.installation import installation_coefficients as installation_coefficients
    from .reporting.html_page import render_html as render_html
    from .reporting.notebook import choose as choose
    from .reporting.notebook import optimise_layout as optimise_layout
    from .reporting.notebook import parts as parts
    from .reporting.notebook import requirements as requirements
    from .reporting.notebook import sweep as sweep
    from .reporting.notebook import verify as verify
    from .reporting.notebook_display import tradeoff_plot as tradeoff_plot
    from .reporting.report_folder import write_report as write_report
    from .reporting.studies import run_study as run_study

_API = {
    "omega_minmin": "physics.accuracy", "optimal_rate_error": "physics.accuracy",
    "region_lower_boundary": "physics.accuracy", "accel_error_budget": "physics.accuracy",
    "installation_coefficients": "physics.installation",
    "MotionEnvelope": "physics.envelope", "AccelerometerArray": "physics.array",
    "layout": "physics.builtin_layouts", "load_array": "io.array_files",
    "Designs": "derivation.design_points", "Tolerance": "derivation.tolerances",
    "design_points": "io.design_input", "allocate": "derivation.allocation",
    "allocate_lever_arm": "derivation.lever_arm_allocation", "sweep": "reporting.notebook",
    "verify": "reporting.notebook", "load_study": "io.study_files",
    "run_study": "reporting.studies", "render_html": "reporting.html_page",
    "write_report": "reporting.report_folder", "InputError": "errors",
    "requirements": "reporting.notebook", "parts": "reporting.notebook",
    "choose": "reporting.notebook", "optimise_layout": "reporting.notebook",
    "DesignGrid": "derivation.design_points", "LeverArmDesign": "derivation.tolerances",
    "Executor": "execution.executors", "LocalExecutor": "execution.executors",
    "DaskExecutor": "execution.executors", "tradeoff_plot": "reporting.notebook_display",
}
"""Public name -> the module (below this package) that defines it."""

_RENAMED = {"design_points": "designs"}  # public name -> its name in the module

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name not in _API:
        raise AttributeError(f"module 'gfimu_design' has no attribute {name!r}")
    module = importlib.import_module(f".{_API[name]}", __name__)
    value = getattr(module, _RENAMED.get(name, name))
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_API))
