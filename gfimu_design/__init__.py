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

Everything else lives in the layers, each importing only those listed before it:
:mod:`.physics` (the paper's relations, SI floats), :mod:`.derivation` (design points,
tolerances, allocation, sweeps), :mod:`.simulation` (proof by simulation),
:mod:`.execution` (local processes or Dask), :mod:`.io` (units, fields, files, column
names), :mod:`.reporting` (studies, HTML reports, plots), :mod:`.cli` (the command);
``docs/architecture.md`` draws the map.
"""

import importlib

from .version import __version__

_API = {
    "omega_minmin": "physics.accuracy", "optimal_rate_error": "physics.accuracy",
    "region_lower_boundary": "physics.accuracy", "accel_error_budget": "physics.accuracy",
    "installation_coefficients": "physics.installation",
    "MotionEnvelope": "physics.envelope", "AccelerometerArray": "physics.array",
    "layout": "physics.builtin_layouts", "load_array": "io.array_files",
    "Designs": "derivation.design_points", "Tolerance": "derivation.tolerances",
    "design_points": "io.design_input", "allocate": "derivation.allocation",
    "allocate_lever_arm": "derivation.allocation", "sweep": "reporting.notebook",
    "verify": "reporting.notebook", "load_study": "reporting.studies",
    "run_study": "reporting.studies", "render_html": "reporting.html_page",
    "write_report": "reporting.report_folder", "InputError": "errors",
    "requirements": "reporting.notebook", "parts": "reporting.notebook",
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
