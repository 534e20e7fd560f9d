"""Calibration-route tables: TOML files of the ε and η each way of calibrating an array
reaches, read into :class:`~gfimu_design.buying.calibration.Route` (SI).

The built-in table, ``gfimu_design/io/catalogue/calibration_routes.toml`` (shipped with this
module), holds the published figures; a user's file in the same schema adds routes after the
built-in ones (or, with ``builtin=False``, replaces them)::

    [practice]                                  # the built-in table's; a user's file may not
    misalignment = "10 arcsec"                  # set it again
    position = "1 um"
    note = "below about 10″ of ε or 1 µm of η is beyond published practice"

    [[route]]
    name = "rate table, centripetal terms"      # required, unique
    misalignment = { value = "18 arcsec", basis = "D", note = "as the precision stage" }
    position = { value = "10 um", basis = "D", note = "100 ppm × 0.1 m" }   # both optional
    limit = "scale factor, rate accuracy"       # required: what limits it
    source = "Nieminen et al."                  # required: where the figures come from

``basis`` is V (read in the source), D (derived from its data) or U (a secondary source).
Routes are listed from the least demanding: the first that reaches a sheet's ε and η is its
route (:meth:`gfimu_design.buying.calibration.Routes.route_for`).
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from ..buying.calibration import BASES, Practice, Reach, Route, Routes
from ..errors import InputError
from ..physics.checks import at_most, positive
from .fields import quantity
from .toml_files import load_toml, read_entries
from .units import ANGLE, LENGTH

LINE_KINDS = {"misalignment": ANGLE, "position": LENGTH}
MOST = {"misalignment": (math.pi / 2, "90°"), "position": (1.0, "1 m")}
"""The largest ε (90°) and η (1 m) a route may be said to reach: past them a figure is a
typing slip (a unit left out), not a calibration."""
REQUIRED = ("name", "limit", "source")


def builtin_routes() -> Path:
    """The path of the route table shipped with the package."""
    return Path(str(resources.files("gfimu_design.io") / "catalogue"
                    / "calibration_routes.toml"))


def _reach(raw, field: str) -> Reach:
    if not isinstance(raw, dict) or set(raw) - {"value", "basis", "note"} or "value" not in raw:
        raise InputError(field, "a table { value = \"…\", basis = \"V\", note = \"…\" }", raw)
    basis = raw.get("basis", "U")
    if basis not in BASES:
        raise InputError(f"{field}.basis", "V (read in the source), D (derived) or U "
                                           "(secondary)", basis)
    line = field.rpartition(".")[2]
    most, shown = MOST[line]
    value = quantity(raw["value"], f"{field}.value", LINE_KINDS[line],
                     lambda v, f: at_most(positive(v, f), f, most, shown))
    return Reach(value, basis, str(raw.get("note", "")))


def _route(raw, field: str) -> Route:
    if not isinstance(raw, dict):
        raise InputError(field, "a table of name, limit, source and the lines it reaches", raw)
    for key in raw:
        if key not in (*REQUIRED, *LINE_KINDS):
            raise InputError(f"{field}.{key}", f"a key among {', '.join((*REQUIRED, *LINE_KINDS))}",
                             key)
    for key in REQUIRED:
        if not (isinstance(raw.get(key), str) and raw[key].strip()):
            raise InputError(f"{field}.{key}", "a non-empty text (it is required)",
                             raw.get(key))
    lines = {line: _reach(raw[line], f"{field}.{line}") if line in raw else None
             for line in LINE_KINDS}
    return Route(raw["name"], lines["misalignment"], lines["position"], raw["limit"],
                 raw["source"])


def _practice(raw) -> Practice:
    if not isinstance(raw, dict) or set(raw) != {"misalignment", "position", "note"}:
        raise InputError("practice", "a table of misalignment, position and note", raw)
    return Practice(quantity(raw["misalignment"], "practice.misalignment", ANGLE, positive),
                    quantity(raw["position"], "practice.position", LENGTH, positive),
                    str(raw["note"]))


def load_route_file(path: str | Path, builtin: bool = False):
    """The routes of one file (and its [practice], which only the built-in table has), or
    InputError naming the file, line and key."""
    data = load_toml(path)
    allowed = {"route", "practice"} if builtin else {"route"}
    if set(data) - allowed or not isinstance(data.get("route"), list):
        raise InputError("route", "a table of [[route]] entries and nothing else",
                         ", ".join(data) or "an empty file", str(path),
                         note="[practice] is the built-in table's: a file of your own may "
                              "not set it" if "practice" in data else None)
    routes = read_entries(path, data["route"], "route", _route)
    return routes, _practice(data["practice"]) if builtin else None


def load_routes(paths=(), builtin: bool = True) -> Routes:
    """The built-in routes (unless ``builtin`` is false) and those of the files ``paths``, in
    that order, with the limits of published practice; a name two routes share is
    refused."""
    routes, practice = load_route_file(builtin_routes(), builtin=True)
    routes = list(routes) if builtin else []
    seen = {route.name: str(builtin_routes()) for route in routes}
    for path in paths:
        for route in load_route_file(path)[0]:
            if route.name in seen:
                raise InputError("route.name", f"a name not already in {seen[route.name]}",
                                 route.name, str(path))
            seen[route.name] = str(path)
            routes.append(route)
    assert practice is not None
    return Routes(tuple(routes), practice)
