"""Study files: TOML files that name what to compute — their format, read and checked into a
:class:`Study` of :class:`TableSpec` (SI values, defaults filled); what each table kind
computes is :mod:`gfimu_design.reporting.studies`.

A study file, kept under version control, looks like::

    [study]
    title = "Table 1 and Fig. 4: the lowest measurable rate"   # required
    notes = "Free text, shown in the report (escaped)."         # optional
    name = "table1_fig4"                                        # optional: the file's stem
    executor = "local"           # or "dask": where sweep and Monte Carlo chunks run
    scheduler = "tcp://scheduler.example:8786"  # dask only: a running cluster (else LocalCluster)
    workers = 2                  # local processes, or LocalCluster workers (default: cores)

    [[tables]]                   # one or more; each becomes NAME.csv and a report section
    name = "table1"
    kind = "omega_minmin"        # see KINDS
    lever_arm = "0.1 m"
    accel_error = ["0.0001 m/s^2", "0.001 m/s^2"]   # a list, or an axis "START:STOP:N[:log]"

    [[tables]]
    name = "requirements"
    kind = "allocation"          # the design point or sweep of gfimu_design.io.design_input
    method = "auto"
    [tables.design]
    lever_arm = "5 mm:200 mm:40:log"
    [tables.tolerances.position]
    lower = "2 um"
    [tables.lever_arm_range]     # optional: the lever arm as a design variable

Kinds and their keys (every key optional unless marked; quantities take units), the table
KINDS:

``omega_minmin`` (Table 1, Fig. 4)
    ``accel_error`` (required), ``lever_arm`` (required), ``convention``, ``relative_error``.
``region`` (Fig. 3)
    ``accel_error`` (required), ``lever_arm`` (required), ``rate_error`` (required axis),
    ``convention``, ``relative_error``.
``budget`` (Fig. 5)
    ``omega_min`` (required), ``rate_error`` (required), ``lever_arm`` (required),
    ``convention``.
``installation`` (the worked example of (10))
    ``specific_force``, ``omega_max``, ``lever_arm`` (required), ``angular_accel``,
    ``bounds`` (a list of grades; default all).
``allocation`` (requirements, sweeps, trade-offs)
    sub-tables ``design``, ``tolerances``, ``lever_arm_range`` as in gfimu_design.io.design_input;
    ``method``; ``joint_beside = true`` puts the ``joint`` grade's sheet beside each row
    (its tolerances ``joint_*``, how many times looser ``joint_looser_*``, the cost ratio);
    ``temperature_range`` and ``range_headroom`` (as for ``parts``): what a single point's
    complete sheet (its measurement range, noise line, count; each line's meaning) is read
    over. A single point's table carries that sheet, and where infeasible its ways out
    (``remedies``).
``verification`` (proof by simulation of one design point, in each bound grade)
    sub-tables ``design``, ``tolerances``; ``bounds``, ``units``, ``states``,
    ``adversarial``, ``seed`` (whole numbers).
``parts`` (catalogue parts checked against one design point's sheet, each re-allocated)
    sub-tables ``design``, ``tolerances``; ``temperature_range`` ("LOW:HIGH" in °C),
    ``range_headroom``, ``catalogues`` (a list of your own catalogue files, beside the built-in
    one; paths relative to the study file), ``parts`` (a list of part names among them;
    default every part). Each part with its verdict (:mod:`gfimu_design.io.part_verdicts`).
``choose`` (the designs a buyer can order: gfimu_design.buying.design_choice)
    the keys of ``parts``, and ``housing`` ("60 mm cube"; without it, lever arms up to the
    design's), ``layouts`` (among six, nine, tetrahedron; default all three).
``layouts`` (built-in layouts compared like for like: gfimu_design.derivation.layout_comparison)
    ``layouts`` (a list; default all), ``lever_arm`` or ``housing`` ("60 mm cube": each
    layout at the largest lever arm that fits), ``specific_force``, ``omega_max``,
    ``accel_error``, ``omega_min``, ``rate_error`` (required), ``angular_accel``,
    ``relative_error``.
``layout_optimisation`` (positions and axes optimised in a housing:
gfimu_design.derivation.layout_optimisation)
    sub-tables ``design``, ``tolerances`` (one point; its grade certifies the result);
    ``housing`` (default "60 mm cube"), ``accelerometers`` (default 12), ``mount`` (single,
    triad), ``axes`` (radial, free), ``criterion`` (cost, crb, condition), ``starts``,
    ``seed``, ``evaluations`` (whole numbers).

:func:`load_study` reads and checks a file (every error names the file, line and key);
:func:`table_spec` checks one table's entries (for a table made in a notebook).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..derivation.choices import METHODS
from ..derivation.tolerances import TOLERANCES
from ..errors import InputError
from ..execution.executors import EXECUTORS, MAX_WORKERS, SCHEDULER_ADDRESS
from ..physics.accuracy import DEFAULT_CONVENTION, DEFAULT_RELATIVE_ERROR
from ..physics.builtin_layouts import LAYOUTS
from ..physics.grades import PROVED_BOUNDS, SEPARATE_BOUNDS
from ..simulation.defaults import DEFAULT_ADVERSARIAL, DEFAULT_SEED, DEFAULT_STATES, DEFAULT_UNITS
from . import design_input
from .fields import axis, choice, housing, quantity
from .parts_catalogue import load_catalogues
from .toml_files import find_line, load_toml, read_bytes

SETTING_DEFAULTS = {"convention": DEFAULT_CONVENTION, "relative_error": DEFAULT_RELATIVE_ERROR}


@dataclass(frozen=True)
class TableSpec:
    """One table of a study: its name, kind and resolved parameters (SI, defaults filled)."""

    name: str
    kind: str
    params: dict


@dataclass(frozen=True)
class Study:
    """A study: its name, title, notes and tables."""

    name: str
    title: str
    tables: tuple[TableSpec, ...]
    notes: str = ""
    source: str | None = None
    executor: str = "local"
    scheduler: str | None = None
    workers: int | None = None
    inputs: tuple[dict, ...] = ()
    """Every file the study read besides itself: ``{table, path, sha256}`` (absolute path)."""
    typed: tuple[tuple[str, str], ...] = ()
    """The inputs as the user typed them, units included: (what, text) pairs (a command line
    and its config file, or each table of a study file), for the report's inputs block."""
    lead: str = ""
    """The decision the report leads with (``choose``'s buy), "" where its verdicts are."""

    def resolved(self) -> dict:
        """The study with every default filled in, JSON-ready (for the manifest)."""
        return {"name": self.name, "title": self.title, "notes": self.notes,
                "source": self.source, "executor": self.executor, "scheduler": self.scheduler,
                "workers": self.workers, "inputs": list(self.inputs),
                "tables": [{"name": t.name, "kind": t.kind, **_json_ready(t.params)}
                           for t in self.tables]}


def _json_ready(value):
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if hasattr(value, "__dataclass_fields__"):
        return {k: _json_ready(getattr(value, k)) for k in value.__dataclass_fields__}
    return value


def _values(raw, field_name: str) -> np.ndarray:
    """A list of quantities, one quantity, or an axis, as an SI array."""
    if isinstance(raw, list):
        if not raw:
            raise InputError(field_name, "a non-empty list of quantities", raw)
        return np.array([quantity(item, field_name) for item in raw])
    return axis(raw, field_name)


def _checked(test, expected: str):
    """A reader that returns the raw value where ``test(raw)`` holds, else InputError."""
    def read(raw, key):
        if not test(raw):
            raise InputError(key, expected, raw)
        return list(raw) if isinstance(raw, list) else raw
    return read


def _list_of(allowed, what: str):
    return _checked(lambda raw: isinstance(raw, list) and bool(raw)
                    and all(isinstance(item, str) and item in allowed for item in raw),
                    f"a list of {what}")


READERS = {
    "values": _values,
    "quantity": lambda raw, key: quantity(raw, key),
    "choice": lambda raw, key: choice(raw, key),
    "housing": lambda raw, key: housing(raw, key),
    "method": _checked(lambda raw: raw in METHODS, f"one of {', '.join(METHODS)}"),
    "flag": _checked(lambda raw: isinstance(raw, bool), "true or false"),
    "count": _checked(lambda raw: isinstance(raw, int) and not isinstance(raw, bool)
                      and raw >= 0, "a whole number >= 0"),
    "text": _checked(lambda raw: isinstance(raw, str), "a text"),
    "names": _checked(lambda raw: isinstance(raw, list) and bool(raw)
                      and all(isinstance(n, str) for n in raw), "a non-empty list of names"),
    "layouts": _list_of(LAYOUTS, f"layouts among {', '.join(LAYOUTS)}"),
    "bounds": _list_of(PROVED_BOUNDS, f"bound grades among {', '.join(PROVED_BOUNDS)}"),
    "table": _checked(lambda raw: isinstance(raw, dict), "a table"),
}
"""How each key of a table kind is read: reader name -> ``read(raw, key)`` (SI, checked)."""


def _allocation_params(params: dict) -> dict:
    design = params.get("design", {})
    entries = params.get("tolerances", {})
    for tolerance, fields in entries.items():
        if not isinstance(fields, dict):
            raise InputError(f"tolerances.{tolerance}", "a table of lower, upper, …, fixed")
    lever_range = params.get("lever_arm_range")
    if lever_range and params.get("joint_beside"):
        raise InputError("joint_beside", "false with a lever_arm_range (the joint grade's "
                                         "sheet is of a given lever arm)", True)
    return {
        "grid": design_input.grid(design, axes_allowed=True, closed_form=bool(lever_range)),
        "tolerances": design_input.tolerance_overrides(entries),
        "lever_arm_range": design_input.lever_arm_range(lever_range) if lever_range else None,
        "method": params.get("method", "auto"),
        "joint_beside": params.get("joint_beside", False),
        "terms": design_input.purchase_terms(params),
    }


def _verification_params(params: dict) -> dict:
    allocation = _allocation_params({k: v for k, v in params.items()
                                     if k in ("design", "tolerances")})
    if allocation["grid"].count != 1:
        raise InputError("design", "a single design point to verify (no axes)")
    return {"grid": allocation["grid"], "tolerances": allocation["tolerances"],
            "bounds": params.get("bounds", list(SEPARATE_BOUNDS)),
            "units": params.get("units", DEFAULT_UNITS),
            "states": params.get("states", DEFAULT_STATES),
            "adversarial": params.get("adversarial", DEFAULT_ADVERSARIAL),
            "seed": params.get("seed", DEFAULT_SEED)}


def _parts_params(params: dict) -> dict:
    allocation = _allocation_params({k: v for k, v in params.items()
                                     if k in ("design", "tolerances")})
    if allocation["grid"].count != 1:
        raise InputError("design", "a single design point to check parts against (no axes)")
    terms = design_input.purchase_terms(params)
    catalogue = load_catalogues(params.get("catalogues", ()))
    names = params.get("parts", [part.name for part in catalogue])
    known = {part.name: part for part in catalogue}
    for name in names:
        if name not in known:
            raise InputError("parts", f"names of the catalogues' parts ({', '.join(known)})",
                             name)
    return {"grid": allocation["grid"], "tolerances": allocation["tolerances"],
            "terms": terms, "parts": [known[name] for name in names]}


def _choose_params(params: dict) -> dict:
    from ..buying.design_choice import LAYOUTS as OBSERVING

    parts = _parts_params({k: v for k, v in params.items() if k != "layouts" and k != "housing"})
    layouts = params.get("layouts", list(OBSERVING))
    if not set(layouts) <= set(OBSERVING):
        raise InputError("layouts", f"layouts among {', '.join(OBSERVING)} (those that observe "
                                    "the rate)", layouts)
    return {**parts, "layouts": tuple(layouts), "housing": params.get("housing")}


def _layouts_params(params: dict) -> dict:
    if ("lever_arm" in params) == ("housing" in params):
        raise InputError("lever_arm", "either lever_arm or housing (one of them)")
    return {"layouts": list(LAYOUTS), "angular_accel": 0.0, "lever_arm": None,
            "housing": None, "relative_error": DEFAULT_RELATIVE_ERROR, **params}


def _layout_optimisation_params(params: dict) -> dict:
    from ..derivation.layout_optimisation import (
        DEFAULT_STARTS,
        MAX_EVALUATIONS,
        LayoutProblem,
    )

    allocation = _allocation_params({k: v for k, v in params.items()
                                     if k in ("design", "tolerances")})
    if allocation["grid"].count != 1:
        raise InputError("design", "a single design point to place the accelerometers for "
                                   "(no axes)")
    count = params.get("accelerometers", 12)
    problem = LayoutProblem(count, params.get("housing") or housing("60 mm cube"),
                            allocation["grid"].designs(), params.get("criterion", "cost"),
                            params.get("mount", "single"),
                            params.get("axes", "free" if count >= 12 else "radial"),
                            allocation["tolerances"])
    return {"problem": problem, "starts": params.get("starts", DEFAULT_STARTS),
            "seed": params.get("seed", 0), "evaluations": params.get("evaluations",
                                                                     MAX_EVALUATIONS)}


def _with_settings(*names: str, **defaults):
    """A finisher that fills the settings ``names`` (SETTING_DEFAULTS) and ``defaults``."""
    def finish(params: dict) -> dict:
        return {**{name: SETTING_DEFAULTS[name] for name in names}, **defaults, **params}
    return finish


@dataclass(frozen=True)
class TableKind:
    """One kind of study table: its keys (key -> (reader of READERS, required)), how its
    parameters are completed (defaults filled, sub-tables read), and whether it has the
    design sub-tables ``[tables.design]``, ``[tables.tolerances]``."""

    keys: dict[str, tuple[str, bool]]
    finish: Callable[[dict], dict]
    design: bool = False


_DESIGN_KEYS = {"design": ("table", False), "tolerances": ("table", False)}
_SETTINGS_KEYS = {"convention": ("choice", False), "relative_error": ("quantity", False)}
KINDS: dict[str, TableKind] = {
    "omega_minmin": TableKind({"accel_error": ("values", True), "lever_arm": ("quantity", True),
                               **_SETTINGS_KEYS},
                              _with_settings("convention", "relative_error")),
    "region": TableKind({"accel_error": ("values", True), "lever_arm": ("quantity", True),
                         "rate_error": ("values", True), **_SETTINGS_KEYS},
                        _with_settings("convention", "relative_error")),
    "budget": TableKind({"omega_min": ("values", True), "rate_error": ("values", True),
                         "lever_arm": ("quantity", True), "convention": ("choice", False)},
                        _with_settings("convention")),
    "installation": TableKind({"specific_force": ("quantity", True),
                               "omega_max": ("quantity", True), "lever_arm": ("quantity", True),
                               "angular_accel": ("quantity", False),
                               "bounds": ("bounds", False)},
                              _with_settings(angular_accel=0.0, bounds=list(SEPARATE_BOUNDS))),
    "allocation": TableKind({**_DESIGN_KEYS, "lever_arm_range": ("table", False),
                             "method": ("method", False), "joint_beside": ("flag", False),
                             "temperature_range": ("text", False),
                             "range_headroom": ("quantity", False)}, _allocation_params, True),
    "verification": TableKind({**_DESIGN_KEYS, "bounds": ("bounds", False),
                               "units": ("count", False), "states": ("count", False),
                               "adversarial": ("count", False), "seed": ("count", False)},
                              _verification_params, True),
    "parts": TableKind({**_DESIGN_KEYS, "temperature_range": ("text", False),
                        "range_headroom": ("quantity", False), "parts": ("names", False),
                        "catalogues": ("names", False)},
                       _parts_params, True),
    "choose": TableKind({**_DESIGN_KEYS, "temperature_range": ("text", False),
                         "range_headroom": ("quantity", False), "parts": ("names", False),
                         "catalogues": ("names", False), "housing": ("housing", False),
                         "layouts": ("layouts", False)}, _choose_params, True),
    "layouts": TableKind({"layouts": ("layouts", False), "lever_arm": ("quantity", False),
                          "housing": ("housing", False), "specific_force": ("quantity", True),
                          "omega_max": ("quantity", True), "angular_accel": ("quantity", False),
                          "accel_error": ("quantity", True), "omega_min": ("quantity", True),
                          "rate_error": ("quantity", True),
                          "relative_error": ("quantity", False)}, _layouts_params),
    "layout_optimisation": TableKind({**_DESIGN_KEYS, "housing": ("housing", False),
                                      "accelerometers": ("count", False),
                                      "mount": ("text", False), "axes": ("text", False),
                                      "criterion": ("text", False), "starts": ("count", False),
                                      "seed": ("count", False),
                                      "evaluations": ("count", False)},
                                     _layout_optimisation_params, True),
}
"""Every kind of study table (module docstring), by name."""


def table_spec(name: str, kind: str, entries: dict) -> TableSpec:
    """A checked TableSpec from raw entries (as in a study file); InputError names the key."""
    if not isinstance(kind, str) or kind not in KINDS:
        raise InputError("kind", f"one of {', '.join(KINDS)}", kind)
    keys = KINDS[kind].keys
    for key in entries:
        if key not in keys:
            raise InputError(key, f"a key of a {kind!r} table: {', '.join(keys)}", key)
    for key, (_, required) in keys.items():
        if required and key not in entries:
            raise InputError(key, f"a value (required for a {kind!r} table)")
    params = {key: READERS[keys[key][0]](raw, key) for key, raw in entries.items()}
    return TableSpec(name, kind, KINDS[kind].finish(params))


STUDY_KEYS = ("name", "title", "notes", "executor", "scheduler", "workers")


def load_study(path: str | Path) -> Study:
    """Read and check a study file; InputError names the file, the line and the key."""
    path = Path(path)
    config = load_toml(path)
    for section in config:
        if section not in ("study", "tables"):
            raise InputError(section, "a section among study, tables",
                             where=f"{path}: [{section}]")
    head = _study_head(path, config.get("study"))
    if "scheduler" in head and head.get("executor", "local") != "dask":
        raise _located(path, InputError("scheduler", "no scheduler with the local executor (a "
                                                     "scheduler is Dask's; executor = \"dask\")",
                                        head["scheduler"]), ["[study]"], "study.")
    tables = config.get("tables")
    if not isinstance(tables, list) or not tables:
        raise InputError("tables", "one or more [[tables]]", where=f"{path}: tables")
    specs, inputs = _table_specs(path, tables)
    return Study(name=head.get("name", path.stem), title=head["title"],
                 notes=head.get("notes", ""), tables=specs, source=str(path),
                 executor=head.get("executor", "local"), scheduler=head.get("scheduler"),
                 workers=head.get("workers"), inputs=inputs, typed=typed_tables(tables))


def typed_tables(tables: list[dict]) -> tuple[tuple[str, str], ...]:
    """Each table of a study file as typed, ``key = value`` by dotted key; tables typed
    alike are one entry, named by all of them."""
    texts: dict[str, list[str]] = {}
    for table in tables:
        entries = {k: v for k, v in table.items() if k != "name"}
        texts.setdefault("; ".join(_typed_entries(entries)), []).append(str(table.get("name")))
    return tuple((", ".join(names), text) for text, names in texts.items())


def _typed_entries(entries: dict, prefix: str = "") -> list[str]:
    """``key = value`` for every leaf of ``entries`` (values as written in TOML)."""
    lines = []
    for key, value in entries.items():
        if isinstance(value, dict):
            lines += _typed_entries(value, f"{prefix}{key}.")
        else:
            lines.append(f"{prefix}{key} = {json.dumps(value, ensure_ascii=False)}")
    return lines


def _located(path: Path, err: InputError, headers: list[str], prefix: str) -> InputError:
    """``err`` located at the file, line and dotted key it came from."""
    key = err.field.split(".")[-1]  # the key as written on its line
    line = find_line(path, headers, key)
    return err.at(f"{path}:{line}: {prefix}{err.field}" if line else
                  f"{path}: {prefix}{err.field}")


def _study_head(path: Path, head) -> dict:
    """The ``[study]`` table, checked: a title, known keys, a name usable as a folder name."""
    if not isinstance(head, dict) or not isinstance(head.get("title"), str):
        raise InputError("study.title", "a [study] section with a title",
                         where=f"{path}: study.title")
    if not head["title"].strip():  # the report's heading
        raise _located(path, InputError("title", "a title that is not blank", head["title"]),
                       ["[study]"], "study.")
    for key, value in {"name": path.stem, **head}.items():
        expected = _study_key_expected(key, value)
        if expected:
            given = value if key in head else f"{value} (the file's name, the default)"
            raise _located(path, InputError(key, expected, given), ["[study]"], "study.")
    return head


def _study_key_expected(key: str, value) -> str | None:
    """What a ``[study]`` key should have been, or None where ``value`` is fine."""
    if key not in STUDY_KEYS:
        return f"a key among {', '.join(STUDY_KEYS)}"
    if key == "workers":
        ok = isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= MAX_WORKERS
        return None if ok else f"a whole number from 1 to {MAX_WORKERS}"
    if not isinstance(value, str):
        return "a text"
    if key == "executor" and value not in EXECUTORS:
        return f"one of {', '.join(EXECUTORS)}"
    if key == "name" and not value.isidentifier():
        return "a name of letters, digits and _ (it names the report folder)"
    if key == "scheduler" and not SCHEDULER_ADDRESS.match(value):
        return "a scheduler address such as tcp://HOST:8786"
    return None


def _beside(path: Path, entries: dict) -> tuple[dict, list[dict]]:
    """``entries`` with a design's array file and a parts table's ``catalogues`` resolved
    against the study file's folder (as a ``--config`` file's are), and those files' records
    (absolute path and content hash)."""
    records = []

    def resolved(name: str) -> str:
        where = (path.parent / name).resolve()
        record = {"path": str(where)}
        if where.is_file():
            record["sha256"] = hashlib.sha256(read_bytes(where)).hexdigest()
        records.append(record)
        return str(where)

    design = entries.get("design")
    if isinstance(design, dict) and isinstance(design.get("array"), str):
        entries = {**entries, "design": {**design, "array": resolved(design["array"])}}
    catalogues = entries.get("catalogues")
    if isinstance(catalogues, list) and all(isinstance(c, str) for c in catalogues):
        entries = {**entries, "catalogues": [resolved(c) for c in catalogues]}
    return entries, records


def _table_specs(path: Path, tables: list) -> tuple[tuple[TableSpec, ...], tuple[dict, ...]]:
    """Every ``[[tables]]`` entry checked, and the files they read; errors name the file,
    line and key."""
    specs, names, inputs = [], set(), []
    for index, entries in enumerate(tables):
        headers = ["[[tables]]"] * (index + 1)
        prefix = f"tables[{index}]."
        if not isinstance(entries, dict):
            raise InputError(f"tables[{index}]", "a [[tables]] table of keys",
                             where=f"{path}: tables[{index}]")
        entries = dict(entries)
        name, kind = entries.pop("name", None), entries.pop("kind", None)
        if not isinstance(name, str) or not name.isidentifier() or name in names:
            raise _located(path, InputError("name", "a unique name of letters, digits and _",
                                            name), headers, prefix)
        names.add(name)
        entries, read = _beside(path, entries)
        inputs += [{"table": name, **record} for record in read]
        try:
            specs.append(table_spec(name, kind, entries))
        except InputError as err:
            sub, dotted = _place(err.field, kind, entries)
            raise _located(path, err.__class__(dotted, err.expected, err.got),
                           headers + ([f"[tables.{sub}]"] if sub else []), prefix) from None
    return tuple(specs), tuple(inputs)


def _place(field_name: str, kind, entries: dict) -> tuple[str | None, str]:
    """The sub-table (if any) and the dotted name, within its table, of a field that failed.

    Fields of an allocation table come from its sub-tables: ``position.fixed`` from
    ``[tables.tolerances.position]``, ``lever_arm_range.lower`` from ``[tables.lever_arm_range]``,
    a design field such as ``lever_arm`` from ``[tables.design]``.
    """
    head = field_name.split(".")[0]
    has_design = isinstance(kind, str) and kind in KINDS and KINDS[kind].design
    if not has_design or field_name in entries or field_name == "kind":
        return None, field_name
    if head == "tolerances":
        return field_name, field_name
    if head in TOLERANCES:
        return f"tolerances.{head}", f"tolerances.{field_name}"
    if head == "lever_arm_range":
        return head, field_name
    return "design", f"design.{field_name}"
