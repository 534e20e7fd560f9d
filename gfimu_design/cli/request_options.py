"""The options of a design request (``requirements``, ``sweep``, ``verify``), and the design
points, tolerances and lever-arm range they (over a ``--config`` file) describe.

Every value remembers where it came from (an option, or the file, line and key), so that a
bad value is reported there.
"""

from __future__ import annotations

import os

from ..derivation.choices import COMBINATIONS, METHODS
from ..derivation.tolerances import TOLERANCES
from ..errors import InputError
from ..io.fields import DEFAULT_DESIGN, DESIGN_AXES
from ..io.toml_files import load_toml, read_bytes
from .options import add_array, add_bound, add_convention, add_housing, field_option, option_name

CONFIG_SECTIONS = ("design", "tolerances", "lever_arm_range", "purchase")
PURCHASE_FIELDS = ("range_headroom", "temperature_range")
"""Keys of a config file's ``[purchase]`` section (read by ``requirements`` and ``parts``)."""
DESIGN_OPTIONS = (*DESIGN_AXES, "noise_bandwidth", "noise_sigmas", "convention",
                  "bound", "combination", "layout", "array", "housing", "yield_fraction",
                  "yield_model")


def add_request(p, axes: bool, bound: bool = True):
    """The options of a design request (``axes``: quantities may be sweep axes; ``bound``:
    an installation-bound grade, where the command takes one)."""
    p.add_argument("--config", metavar="FILE.toml",
                   help="design, tolerances and lever-arm range from a TOML file (options "
                        "override it); schema in gfimu_design/io/design_input.py")
    for name in DESIGN_AXES + ("noise_bandwidth", "noise_sigmas"):
        field_option(p, name, axis=axes and name in DESIGN_AXES, shown=str(DEFAULT_DESIGN[name]))
    add_convention(p, default=None)
    if bound:
        add_bound(p)
        add_yield(p)
    p.add_argument("--combination", choices=tuple(COMBINATIONS), default=None,
                   help="worst: sum of worst cases (default); rss: root-sum-square of k-σ terms "
                        "(statistical: a k-σ budget, not a bound)")
    add_array(p)
    add_housing(p)
    p.add_argument("--fix", action="append", metavar="NAME=Q",
                   help=f"fix a tolerance (a chosen part), NAME one of {', '.join(TOLERANCES)}")
    p.add_argument("--limit", action="append", metavar="NAME=LOWER:UPPER",
                   help="technology limits of a tolerance (UPPER may be inf)")
    p.add_argument("--cost", action="append", metavar="NAME=WEIGHT[:EXPONENT]",
                   help="cost weight (and exponent) of a tolerance")
    p.add_argument("--lever-arm-range", metavar="LOWER:UPPER",
                   help="make the lever arm a design variable within this range")
    p.add_argument("--size-cost", metavar="WEIGHT[:EXPONENT]",
                   help="size cost of the lever arm: weight·(v/upper)^exponent")
    p.add_argument("--method", choices=METHODS, default=None,
                   help="solution path (default auto: the vectorised closed form)")


def add_yield(p):
    """``--yield`` (or ``--yield-fraction``, the field's own name) and ``--yield-model``: what
    the ``yield`` grade asks and assumes."""
    field_option(p, "yield_fraction", shown="0.9973, i.e. 99.73 %", also=("--yield",))
    p.add_argument("--yield-model", metavar="MODEL", default=None,
                   help="with --bound yield: what each line's tolerance is, over production: "
                        "normal (default: a ±3σ limit of a normal spread, of the length for "
                        "a vector error; out-of-spec parts screened out) or uniform (a "
                        "guaranteed maximum, spread flat), then LINE=SPEC (SPEC 3sigma, 95%%"
                        " or max) and LINE correlation=RHO (errors shared within a lot), "
                        "comma-separated: 'normal, position=max, bias correlation=0.5'")


def add_purchase(p):
    """``--range-headroom`` and ``--temperature``: what the complete sheet is read over;
    ``--routes``: the calibration routes its ε and η are read against."""
    field_option(p, "range_headroom", shown="0.25, i.e. 25 %")
    p.add_argument("--temperature", metavar="LOW:HIGH",
                   help="temperature range (°C) the residuals hold over (default -40:85); "
                        "a negative LOW needs '=': --temperature=-20:60")
    p.add_argument("--routes", action="append", metavar="FILE.toml",
                   help="calibration routes of your own (schema in "
                        "gfimu_design/io/calibration_routes.py), after the built-in ones")


def add_report(p):
    """``--report DIR``: the report folder a study would write, from this command."""
    p.add_argument("--report", metavar="DIR",
                   help="also write a report folder to forward (report.html, a CSV per "
                        "table, the requirement sheet, a manifest): new, empty, or a report "
                        "this tool wrote")


def check_report(args) -> None:
    """``--report``'s folder checked before any work (InputError where it is not ours, or
    where it is the path --out names: one would be written, then the other refused)."""
    if getattr(args, "report", None) is not None:
        from ..io.output_paths import check_report_folder

        out = getattr(args, "out", None)
        if out is not None and os.path.abspath(out) == os.path.abspath(args.report):
            raise InputError("report", "a folder other than --out's path", args.report,
                             "--report", note="both would be written there")
        check_report_folder(args.report, "--report")


def typed_inputs(args) -> tuple[tuple[str, str], ...]:
    """The inputs as the user typed them, for a report: the command line and the text of
    its ``--config`` file."""
    import shlex

    typed = [("command", shlex.join(["gfimu-design", *getattr(args, "typed", [])]))]
    if getattr(args, "config", None):
        typed.append((args.config, read_bytes(args.config).decode("utf-8", "replace").strip()))
    return tuple(typed)


def point_tables(grid, tolerances, terms, method: str = "auto", lever_arm=None) -> list:
    """The study table of one design point's requirement (kind ``allocation``; a yield
    sheet's with the joint sheet beside it, and what it saves)."""
    from ..io.study_files import TableSpec
    from ..physics.grades import GRADES

    return [TableSpec("requirements", "allocation", {
        "grid": grid, "tolerances": tolerances, "lever_arm_range": lever_arm,
        "method": method, "joint_beside": GRADES[grid.settings["bound"]].statistical,
        "terms": terms})]


def add_catalogue(p, only: str):
    """``--catalogue`` (files of the user's parts, beside the built-in catalogue) and
    ``--no-builtin-catalogue`` (``only``: what the command then does with theirs alone)."""
    p.add_argument("--catalogue", action="append", metavar="FILE.toml",
                   help="a parts catalogue of your own (schema in "
                        "gfimu_design/io/parts_catalogue.py), beside the built-in one")
    p.add_argument("--no-builtin-catalogue", action="store_true", help=only)
    p.add_argument("--assume", action="append", metavar="PART:LINE=Q",
                   help="a value you state for a line a part's datasheet does not give "
                        "(LINE one of noise_density, bandwidth, bias, scale_factor: the "
                        "residual over the temperature range), e.g. 'ST IIS3DWB:bias=1 mg'; "
                        "marked assumed on every output. A part with a line the sheet needs "
                        "and nobody gives is 'cannot tell', never ranked")


def catalogue(args) -> list:
    """The parts of the built-in catalogue (unless --no-builtin-catalogue) and --catalogue,
    with the values --assume states."""
    from ..io.parts_catalogue import load_catalogues, with_assumptions

    if args.no_builtin_catalogue and not args.catalogue:
        raise InputError("no_builtin_catalogue", "a --catalogue of your own beside it (without "
                                                 "one there is no part)", True,
                         "--no-builtin-catalogue")
    parts = load_catalogues(args.catalogue or (), builtin=not args.no_builtin_catalogue)
    return with_assumptions(parts, args.assume or [])


REMEDY_FIELDS = {"lever_arm_m": "lever_arm", "rate_error_rad_s": "rate_error",
                 "omega_min_rad_s": "omega_min"}


def in_typed_units(remedies: list[dict], args) -> list[dict]:
    """The ways out, each whose field the user typed with a unit (an option, or the config
    file's design) also in that unit: ``value_typed`` ("38.9 mm", "0.43 rev/s"), appended
    to its text."""
    from ..io.fields import FIELDS
    from ..io.units import typed_unit

    design = (_config(args.config)[0].get("design") or {}) if args.config else {}
    shown = []
    for way in remedies:
        field = REMEDY_FIELDS.get(way["key"], "")
        raw = getattr(args, field, None) if field else None
        raw = design.get(field) if raw is None and field else raw
        unit = typed_unit(raw, FIELDS[field].kind, field) if raw is not None else None
        if unit is None or way["value_si"] is None:
            shown.append(way)
            continue
        typed = f"{way['value_si'] / unit[1]:.4g} {unit[0]}"
        shown.append({**way, "value_typed": typed, "text": f"{way['text']} ({typed})"})
    return shown


def config_file(path: str) -> dict:
    """The tables of a ``--config`` file, or InputError where it sets nothing: an empty
    file is more often a copy that failed than a choice, and the defaults would run in its
    name unseen."""
    config = load_toml(path)
    if not config:
        raise InputError("config", f"a config file that sets something (a table among "
                                   f"{', '.join(CONFIG_SECTIONS)})", where=str(path),
                         note="this file sets nothing")
    return config


def housing_of(args):
    """The housing of ``--housing`` (or the config file's design), None where not given."""
    from ..io.fields import housing

    raw = args.housing
    if raw is None and getattr(args, "config", None):
        raw = (config_file(args.config).get("design") or {}).get("housing")
    return None if raw is None else housing(raw, "housing")


def remedy_limits(args, grid):
    """What an infeasible point's ways out are held to: the housing (its largest lever arm
    for the layout: the grid's, where a housing is given), the largest range of the built-in
    catalogue's parts, the calibration routes (buying.remedy_limits)."""
    from ..buying.remedy_limits import Limits
    from ..io.parts_catalogue import load_catalogues

    box = housing_of(args)
    return Limits(float(grid.designs().lever_arm[0]) if box is not None else None,
                  max(max(part.ranges) for part in load_catalogues()),
                  calibration_routes(args), str(box) if box is not None else "")


def calibration_routes(args):
    """The built-in calibration routes and those of ``--routes`` files."""
    from ..io.calibration_routes import load_routes

    return load_routes(args.routes or ())


def purchase_terms(args):
    """The PurchaseTerms of ``--range-headroom`` and ``--temperature`` over the ``[purchase]``
    section of ``--config`` (keys ``range_headroom``, ``temperature_range``), defaults where
    neither gives one. Commands without the options (``sweep``, ``verify``) call it too, so
    that a config file's ``[purchase]`` is checked wherever it is read, not ignored."""
    from ..io import design_input

    given = _purchase_section(args.config) if getattr(args, "config", None) else {}
    if getattr(args, "range_headroom", None) is not None:
        given["range_headroom"] = (args.range_headroom, "--range-headroom")
    if getattr(args, "temperature", None) is not None:
        given["temperature_range"] = (args.temperature, "--temperature")
    try:
        return design_input.purchase_terms({key: raw for key, (raw, _) in given.items()})
    except InputError as err:
        where = given.get(err.field, (None, "--temperature" if err.field == "temperature_range"
                                      else option_name(err.field)))[1]
        raise err.at(where) from None


def _purchase_section(path: str) -> dict:
    """The ``[purchase]`` keys of a config file: raw value and where it is, by key."""
    from ..io.toml_files import key_line

    section = config_file(path).get("purchase", {})
    found = {}
    for key, raw in section.items():
        if key not in PURCHASE_FIELDS:
            raise InputError(f"purchase.{key}", f"a key among {', '.join(PURCHASE_FIELDS)}",
                             where=f"{path}: purchase.{key}")
        line = key_line(path, f"purchase.{key}")
        found[key] = (raw, f"{path}:{line}: purchase.{key}" if line else f"{path}: "
                                                                         f"purchase.{key}")
    return found


def _pairs(items, option: str) -> list[tuple[str, str]]:
    """``NAME=VALUE`` option values as (name, value)."""
    pairs = []
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep or not value.strip():
            raise InputError(option, f"NAME=VALUE with NAME one of {', '.join(TOLERANCES)}",
                             item, "--" + option)
        pairs.append((name.strip(), value.strip()))
    return pairs


def _config(path: str) -> tuple[dict, dict]:
    """A requirements TOML file: its sections, and where each field came from."""
    from ..io.toml_files import key_line

    config = config_file(path)
    design = config.get("design")
    if isinstance(design, dict) and isinstance(design.get("array"), str):
        design["array"] = os.path.join(os.path.dirname(path), design["array"])  # the file's
    origins = {}
    for section, fields in config.items():
        if section not in CONFIG_SECTIONS or not isinstance(fields, dict):
            raise InputError(section, f"a section among {', '.join(CONFIG_SECTIONS)}, each a "
                                      "table of keys", where=f"{path}: [{section}]")
        origins[section] = str(path)  # the file of a key that is missing from it

    def locate(dotted, name):
        line = key_line(path, dotted)
        origins[name] = f"{path}:{line}: {dotted}" if line else f"{path}: {dotted}"

    for key in config.get("design", {}):
        locate(f"design.{key}", key)
    for tol, fields in config.get("tolerances", {}).items():
        if not isinstance(fields, dict):
            raise InputError(f"tolerances.{tol}", "a table of lower, upper, …, fixed",
                             where=f"{path}: tolerances.{tol}")
        for key in fields:
            locate(f"tolerances.{tol}.{key}", f"{tol}.{key}")
        origins[f"tolerances.{tol}"] = f"{path}: [tolerances.{tol}]"
    for key in config.get("lever_arm_range", {}):
        locate(f"lever_arm_range.{key}", f"lever_arm_range.{key}")
    return config, origins


def _set(entries: dict, name: str, fields: dict, origins: dict, option: str) -> None:
    """Fields of tolerance ``name`` given by ``option``, remembered as their origin."""
    entries.setdefault(name, {}).update(fields)
    for key in fields:
        origins[f"{name}.{key}"] = f"{option} ({key})" if len(fields) > 1 or key != "fixed" \
            else option
    origins[f"tolerances.{name}"] = option


def _tolerance_entries(args, config: dict, origins: dict) -> dict:
    """The raw tolerance fields of the file, with ``--fix``, ``--limit``, ``--cost`` over them."""
    entries = {name: dict(fields) for name, fields in config.get("tolerances", {}).items()}
    for name, value in _pairs(args.fix, "fix"):
        _set(entries, name, {"fixed": value}, origins, f"--fix {name}")
    for name, value in _pairs(args.limit, "limit"):
        lower, _, upper = value.partition(":")
        _set(entries, name, {"lower": lower, "upper": upper or "inf"}, origins,
             f"--limit {name}")
    for name, value in _pairs(args.cost, "cost"):
        weight, _, exponent = value.partition(":")
        _set(entries, name, {"weight": weight, **({"exponent": exponent} if exponent else {})},
             origins, f"--cost {name}")
    return entries


def _lever_arm_fields(args, config: dict, origins: dict) -> dict:
    """The raw lever-arm range of the file, with ``--lever-arm-range``, ``--size-cost``."""
    fields = dict(config.get("lever_arm_range", {}))
    given = []
    if args.lever_arm_range:
        lower, _, upper = args.lever_arm_range.partition(":")
        given.append(({"lower": lower, "upper": upper}, "--lever-arm-range"))
    if args.size_cost:
        weight, _, exponent = args.size_cost.partition(":")
        given.append(({"weight": weight, **({"exponent": exponent} if exponent else {})},
                      "--size-cost"))
    for values, option in given:
        fields.update(values)
        origins.update({f"lever_arm_range.{key}": option for key in values})
    return fields


def request(args, axes_allowed: bool):
    """Design points (a DesignGrid), tolerances and the optional lever-arm range."""
    from ..io import design_input

    config, origins = _config(args.config) if args.config else ({}, {})
    design = dict(config.get("design", {}))
    for name in DESIGN_OPTIONS:
        if getattr(args, name, None) is not None:
            design[name], origins[name] = getattr(args, name), option_name(name)
    entries = _tolerance_entries(args, config, origins)
    lever_range = _lever_arm_fields(args, config, origins)
    if lever_range and "housing" in design:
        raise InputError("housing", "no housing with a lever-arm range (the lever arm is then "
                                    "a design variable)", design["housing"],
                         origins.get("housing"))
    try:
        grid = design_input.grid(design, axes_allowed, bool(lever_range), sweep=axes_allowed)
        tolerances = design_input.tolerance_overrides(entries)
        lever_arm = design_input.lever_arm_range(lever_range) if lever_range else None
    except InputError as err:
        if err.where:  # already located (a file of its own, such as an array file)
            raise
        where = origins.get(err.field)
        if where is None and err.field.partition(".")[0] in origins:
            where = f"{origins[err.field.partition('.')[0]]}: {err.field}"
        raise err.at(where or option_name(err.field)) from None
    return grid, tolerances, lever_arm
