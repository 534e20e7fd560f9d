"""The notebook API of a design request: fields as people type them (``"25 mm"``, ``"2 dps"``)
or SI floats in, DataFrames out — the same answers as ``gfimu-design requirements`` and
``gfimu-design parts``, ``sweep`` and ``verify``.

::

    import gfimu_design as g
    sheet = g.requirements(lever_arm="25 mm", omega_min="10 rps", omega_max="50 rps",
                           specific_force="20 G", rate_error="2 dps")
    sheet.status[0], sheet.remedies[0]          # 'infeasible', the ways out
    g.parts(lever_arm="150 mm", specific_force="5 g", bound="joint")
    g.sweep(lever_arm="5 mm:200 mm:40:log", omega_min="1 rps:5 rps:5")
    g.verify(lever_arm="50 mm", bounds=["paper", "tight"], units=50)

Every design field is a named parameter (the fields of :mod:`gfimu_design.io.design_input`;
the built-in design where left out). ``sweep`` and ``verify`` also take design points made
beforehand (``g.design_points``: :class:`Designs` or :class:`DesignGrid`); every
``tolerances`` argument maps a tolerance's name to a
:class:`~gfimu_design.derivation.tolerances.Tolerance` or to a ``[tolerances]`` table of
fields as typed (``{"noise_density": {"fixed": "10 ug/rtHz"}}``). A value of the wrong type
or unit raises :class:`~gfimu_design.errors.InputError` naming the parameter.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

import pandas as pd

from ..buying.parts import flat_row
from ..buying.requirement import derive
from ..derivation.design_points import DesignGrid, Designs
from ..derivation.sweep import sweep_grid
from ..derivation.tolerances import Tolerance, resolve
from ..errors import InputError
from ..execution.executors import Executor
from ..io import design_input
from ..io.calibration_routes import load_routes
from ..io.part_verdicts import judge_parts
from ..io.parts_catalogue import load_catalogues
from ..physics.grades import verified_bounds
from ..simulation.defaults import DEFAULT_ADVERSARIAL, DEFAULT_SEED, DEFAULT_STATES, DEFAULT_UNITS
from ..simulation.verification import verify_point
from .notebook_display import DesignFrame, RequirementFrame

Quantity = float | str
"""A quantity as an SI float, or as typed with its unit (``"25 mm"``, ``"2 dps"``)."""
Tolerances = Mapping[str, Tolerance | Mapping[str, Quantity]]
"""Tolerances by name (bias, scale_factor, cross_axis, noise_density, misalignment,
position): each a Tolerance, or a ``[tolerances]`` table of its fields as typed."""

DESIGN_FIELDS = ("lever_arm", "omega_min", "rate_error", "specific_force", "omega_max",
                 "angular_accel", "convention", "bound", "combination", "layout", "array",
                 "housing", "noise_bandwidth", "noise_sigmas", "yield_fraction", "yield_model")
"""The design fields the functions below name as parameters (io.design_input)."""


def _design_fields(named: dict) -> dict:
    """The design fields among a function's parameters ``named`` that were given."""
    fields = {key: named[key] for key in DESIGN_FIELDS if named.get(key) is not None}
    for key, value in fields.items():
        if key == "array" and isinstance(value, Path):
            fields[key] = str(value)
        elif isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise InputError(key, "a number (SI) or a string as typed (\"25 mm\", \"six\")",
                             type(value).__name__)
    return fields


def _tolerances(tolerances: Tolerances | None) -> dict[str, Tolerance]:
    """The six tolerances with those given put in: Tolerance objects as they are, tables of
    typed fields read as a ``[tolerances]`` table is."""
    if tolerances is None:
        tolerances = {}
    if not isinstance(tolerances, Mapping):
        raise InputError("tolerances", "a mapping of tolerance names to Tolerance objects or "
                                       "tables of fields", type(tolerances).__name__)
    for name, entry in tolerances.items():
        if not isinstance(entry, (Tolerance, Mapping)):
            raise InputError(f"tolerances.{name}", "a Tolerance or a table of its fields",
                             type(entry).__name__)
    tables = {name: entry for name, entry in tolerances.items() if isinstance(entry, Mapping)}
    given = {name: entry for name, entry in tolerances.items() if isinstance(entry, Tolerance)}
    return resolve({**design_input.tolerance_overrides(tables), **given})


def _points(points, fields: dict, axes_allowed: bool) -> Designs | DesignGrid:
    """``points`` as given (Designs or DesignGrid), else the design of ``fields``."""
    if points is None:
        return design_input.grid(fields, axes_allowed, sweep=axes_allowed)  # a sweep
    if not isinstance(points, (Designs, DesignGrid)):
        raise InputError("points", "design points from gfimu_design.design_points (Designs "
                                   "or DesignGrid)", type(points).__name__)
    if fields:
        raise InputError(next(iter(fields)), "no design field beside points (they are its "
                                             "design)")
    return points


def _point(named: dict):
    """The one design point of a function's parameters ``named`` and what its sheet is read
    over (``range_headroom``, ``temperature``)."""
    return (design_input.designs(_design_fields(named)),
            design_input.purchase_terms({"range_headroom": named["range_headroom"],
                                         "temperature_range": named["temperature"]}))


def _flag(value, name: str) -> bool:
    """``value`` if it is True or False, else InputError naming ``name``."""
    if not isinstance(value, bool):
        raise InputError(name, "True or False", value)
    return value


def _executor(executor) -> Executor | None:
    if executor is not None and not isinstance(executor, Executor):
        raise InputError("executor", "None or an executor (gfimu_design.LocalExecutor(2), "
                                     "gfimu_design.DaskExecutor(...))", type(executor).__name__)
    return executor


def sweep(points: Designs | DesignGrid | None = None, *, lever_arm: Quantity | None = None,
          omega_min: Quantity | None = None, rate_error: Quantity | None = None,
          specific_force: Quantity | None = None, omega_max: Quantity | None = None,
          angular_accel: Quantity | None = None, convention: str | None = None,
          bound: str | None = None, combination: str | None = None, layout: str | None = None,
          array: str | Path | None = None, housing: str | None = None,
          noise_bandwidth: Quantity | None = None, noise_sigmas: float | None = None,
          tolerances: Tolerances | None = None, method: str = "auto",
          executor: Executor | None = None, yield_fraction: Quantity | None = None,
          yield_model: str | None = None) -> pd.DataFrame:
    """The allocation of every point of a grid: ``points`` (from ``design_points``) or the
    design fields, each a quantity or an axis ``"5 mm:200 mm:40:log"``; one row per point
    with its ``pareto`` column (:func:`gfimu_design.derivation.sweep.sweep_grid`)."""
    grid = _points(points, _design_fields(locals()), axes_allowed=True)
    return sweep_grid(grid, _tolerances(tolerances), method, _executor(executor))


def verify(points: Designs | DesignGrid | None = None, *, lever_arm: Quantity | None = None,
           omega_min: Quantity | None = None, rate_error: Quantity | None = None,
           specific_force: Quantity | None = None, omega_max: Quantity | None = None,
           angular_accel: Quantity | None = None, convention: str | None = None,
           bound: str | None = None, combination: str | None = None, layout: str | None = None,
           array: str | Path | None = None, housing: str | None = None,
           noise_bandwidth: Quantity | None = None, noise_sigmas: float | None = None,
           tolerances: Tolerances | None = None, bounds: str | Iterable[str] | None = None,
           units: int = DEFAULT_UNITS, states: int = DEFAULT_STATES,
           adversarial: int = DEFAULT_ADVERSARIAL, seed: int = DEFAULT_SEED,
           executor: Executor | None = None, yield_fraction: Quantity | None = None,
           yield_model: str | None = None) -> pd.DataFrame:
    """One design point (``points`` or the design fields) allocated in each grade of
    ``bounds`` (a name or several; default ``verified_bounds`` of its combination: the joint
    grade first, for a worst case) and proved by simulation
    (:func:`gfimu_design.simulation.verification.verify_point`)."""
    design = _points(points, _design_fields(locals()), axes_allowed=False)
    designs = design.designs() if isinstance(design, DesignGrid) else design
    if bounds is None:
        bounds = verified_bounds(designs.combination)
    grades = (bounds,) if isinstance(bounds, str) else tuple(
        bounds if isinstance(bounds, Iterable) else ())
    if not grades or not all(isinstance(grade, str) for grade in grades):
        raise InputError("bounds", "a grade's name or a list of them (paper, tight, search, "
                                   "joint)", bounds)
    return verify_point(designs, _tolerances(tolerances), grades, units, states, adversarial,
                        seed, _executor(executor))


def requirements(*, lever_arm: Quantity | None = None, omega_min: Quantity | None = None,
                 rate_error: Quantity | None = None, specific_force: Quantity | None = None,
                 omega_max: Quantity | None = None, angular_accel: Quantity | None = None,
                 convention: str | None = None, bound: str | None = None,
                 combination: str | None = None, layout: str | None = None,
                 array: str | Path | None = None, housing: str | None = None,
                 noise_bandwidth: Quantity | None = None, noise_sigmas: float | None = None,
                 tolerances: Tolerances | None = None, range_headroom: Quantity | None = None,
                 temperature: str | None = None, joint_sheet: bool = True,
                 yield_fraction: Quantity | None = None, yield_model: str | None = None
                 ) -> pd.DataFrame:
    """The requirement of one design point (the design fields, defaults where left out): one
    row with the complete sheet (``sheet``), the joint grade's sheet beside a worst-case grade
    (``joint_*``, unless ``joint_sheet`` is false), ``witness`` in the joint grade (in the
    yield grade, the worst unit certified) and, where infeasible, ``remedies``
    (:func:`gfimu_design.buying.requirement.derive`); ``temperature`` is the range
    ``"LOW:HIGH"`` in °C the residuals must hold over; with ``bound="yield"``,
    ``yield_fraction`` (P, default 0.9973) and ``yield_model`` (normal or uniform)."""
    designs, terms = _point(locals())
    record, witness = derive(designs, _tolerances(tolerances), terms,
                             joint_sheet=_flag(joint_sheet, "joint_sheet"))
    return RequirementFrame([{**record, "witness": witness}])


def parts(*, lever_arm: Quantity | None = None, omega_min: Quantity | None = None,
          rate_error: Quantity | None = None, specific_force: Quantity | None = None,
          omega_max: Quantity | None = None, angular_accel: Quantity | None = None,
          convention: str | None = None, bound: str | None = None,
          combination: str | None = None, layout: str | None = None,
          array: str | Path | None = None, housing: str | None = None,
          noise_bandwidth: Quantity | None = None, noise_sigmas: float | None = None,
          tolerances: Tolerances | None = None, range_headroom: Quantity | None = None,
          temperature: str | None = None, catalogues: str | Path | Iterable[str | Path] = (),
          builtin_catalogue: bool = True, routes: str | Path | Iterable[str | Path] = (),
          yield_fraction: Quantity | None = None, yield_model: str | None = None
          ) -> pd.DataFrame:
    """Every catalogue part (the built-in one unless ``builtin_catalogue`` is false, and the
    files ``catalogues``: one path or several) checked against the sheet of one design point,
    ranked, with its re-allocation, what it reaches, what calibration must reach with it
    (and the route, from the built-in table and the files ``routes``), its verdict and
    reason: one row per part."""
    designs, terms = _point(locals())
    parts = load_catalogues(_paths(catalogues, "catalogues"),
                            builtin=_flag(builtin_catalogue, "builtin_catalogue"))
    _, checked = judge_parts(designs, _tolerances(tolerances), terms, parts,
                             load_routes(_paths(routes, "routes")))
    return pd.DataFrame([flat_row(c) for c in checked])


def choose(*, omega_min: Quantity | None = None, rate_error: Quantity | None = None,
           specific_force: Quantity | None = None, omega_max: Quantity | None = None,
           angular_accel: Quantity | None = None, lever_arm: Quantity | None = None,
           housing: str | None = None, layouts: Iterable[str] | None = None,
           array: str | Path | None = None,
           noise_bandwidth: Quantity | None = None, noise_sigmas: float | None = None,
           tolerances: Tolerances | None = None, range_headroom: Quantity | None = None,
           temperature: str | None = None, catalogues: str | Path | Iterable[str | Path] = (),
           builtin_catalogue: bool = True, routes: str | Path | Iterable[str | Path] = ()
           ) -> pd.DataFrame:
    """The designs a buyer can order for an envelope, ω* and Δω* — part × built-in layout ×
    lever arm (that fits ``housing``, else up to ``lever_arm``) × calibration route, and
    the ``array`` file of yours beside the built-in layouts —
    certified to meet Δω*, ranked, with a ``pareto`` column: one row per design
    (:func:`gfimu_design.buying.design_choice.choose`); empty where none is. Where one is,
    ``table.attrs["design"]`` is the first's whole record, its sheet included
    (:func:`gfimu_design.buying.design.design_record`, as ``choose --format json`` gives it
    under ``design``), and ``table.attrs["buy"]`` its buy in one sentence."""
    from ..buying.design_choice import LAYOUTS
    from ..buying.design_choice import choose as choose_designs
    from ..io.design_words import buy_text
    from ..io.fields import housing as housing_of

    named = {**locals(), "layout": None, "convention": None, "bound": None,
             "combination": None}
    named.pop("layouts")
    designs, terms = _point(named)
    arrays = {str(array): designs.layout} if array is not None else {}
    parts = load_catalogues(_paths(catalogues, "catalogues"),
                            builtin=_flag(builtin_catalogue, "builtin_catalogue"))
    box = None if housing is None else housing_of(housing)
    table, searched = choose_designs(designs, _tolerances(tolerances), terms, parts,
                                     load_routes(_paths(routes, "routes")), box,
                                     tuple(layouts) if layouts is not None else LAYOUTS, arrays)
    table = DesignFrame(table)
    if searched["design"] is not None:
        table.attrs.update(design=searched["design"], buy=buy_text(searched["design"], box))
    return table


def _paths(given, field: str) -> list:
    """One path or several, as a list; InputError naming ``field`` otherwise."""
    files = [given] if isinstance(given, (str, Path)) else given
    if not isinstance(files, Iterable) or not all(isinstance(f, (str, Path)) for f in files):
        raise InputError(field, "the path of a TOML file, or a list of them",
                         type(given).__name__)
    return list(files)


def optimise_layout(*, accelerometers: int = 12, housing: str = "60 mm cube",
                    mount: str = "single", axes: str | None = None, criterion: str = "cost",
                    omega_min: Quantity | None = None, rate_error: Quantity | None = None,
                    specific_force: Quantity | None = None, omega_max: Quantity | None = None,
                    angular_accel: Quantity | None = None, bound: str | None = None,
                    noise_bandwidth: Quantity | None = None, noise_sigmas: float | None = None,
                    tolerances: Tolerances | None = None, starts: int = 4, seed: int = 0,
                    evaluations: int = 3000) -> pd.DataFrame:
    """``accelerometers`` placed in ``housing`` (single, radial below 12 and free axes from
    12 unless ``axes`` says, or triads) to minimise ``criterion``, certified in ``bound``'s
    grade beside the built-in layouts of the same count — the table of ``gfimu-design
    optimise-layout`` (:func:`gfimu_design.derivation.layout_optimisation.optimise_layout`):
    the optimised layout first, its ``positions_m`` and ``axes`` JSON lists."""
    from ..derivation.layout_optimisation import LayoutProblem
    from ..derivation.layout_optimisation import optimise_layout as optimise
    from ..io.fields import housing as housing_of

    named = {**locals(), "layout": None, "array": None, "lever_arm": None,
             "convention": None, "combination": None, "yield_fraction": None,
             "yield_model": None, "range_headroom": None, "temperature": None}
    for key in ("accelerometers", "mount", "axes", "criterion", "starts", "seed",
                "evaluations", "tolerances"):
        named.pop(key)
    designs, _ = _point(named)
    problem = LayoutProblem(accelerometers, housing_of(housing), designs, criterion, mount,
                            axes or ("free" if accelerometers >= 12 else "radial"),
                            _tolerances(tolerances))
    return optimise(problem, starts, seed, evaluations)[0]
