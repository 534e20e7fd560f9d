"""Parts catalogues: TOML files of accelerometer datasheet figures, read into
:class:`~gfimu_design.buying.parts.Part` (SI).

The built-in catalogue, ``gfimu_design/io/catalogue/accelerometers.toml`` (shipped with this
module), holds the figures of each part as read in its datasheet; a user adds their own
files in the same schema::

    [[part]]
    name = "ADI ADXL355"                  # required, unique across the catalogues
    axes = 3                              # required: sensing axes per package
    ranges = ["2 g", "4 g", "8 g"]        # required: the selectable full-scale ranges
    source = "ADXL354/355 datasheet"      # required: where the figures come from
    noise_density = { value = "25 ug/rtHz", spec = "typ" }      # every figure optional
    bandwidth = { value = "1 kHz", spec = "setting", note = "digital filter 1 Hz–1 kHz" }
    bias_tempco = { value = "0.15 mg", spec = "max", note = "per °C" }
    package = "hermetic LCC"              # optional text
    blank = "scale-factor stability: not in the datasheet"  # which figures are left out, why
    price = 38.5                          # optional: one package, in your currency
    currency = "EUR"                      # with a price: its ISO 4217 code
    kind = "3-axis MEMS accelerometer"    # optional text: what the part is
    maker = "Analog Devices"              # optional text: who makes it
    revision = "Rev B"                    # optional text: the datasheet revision read
    assumed = { scale_factor = "0.1 %" }  # optional: a value you state for a sheet line the
                                          # datasheet does not give (noise_density,
                                          # bandwidth, bias, scale_factor); shown as assumed

Figures (each ``{ value, spec, note }``; ``spec`` one of max, typ, 3sigma, rms, residual,
setting, unstated): ``noise_density`` (a noise density), ``bandwidth`` and
``output_data_rate`` (frequencies), ``bias_stability``, ``bias_over_temperature``,
``bias_tempco`` (accelerations; the tempco per °C), ``scale_factor_stability``,
``scale_factor_over_temperature``, ``scale_factor_tempco`` (per °C),
``scale_factor_nonlinearity`` (of full scale) and ``cross_axis`` (ratios). How each is
checked: :mod:`gfimu_design.buying.parts`. ``assumed`` values (and ``--assume
PART:LINE=Q``, :func:`with_assumptions`) stand for the whole line (the bias residual over the
temperature range, say), never for a datasheet figure: every output marks them assumed.
"""

from __future__ import annotations

import re
from dataclasses import replace
from importlib import resources
from pathlib import Path

from ..buying.parts import ASSUMABLE, ASSUMED, FIGURES, SPECS, Figure, Part
from ..errors import InputError
from ..physics.checks import at_most, positive
from .fields import FREQUENCY, quantity
from .toml_files import load_toml, read_entries
from .units import ACCELERATION, NOISE_DENSITY, RATIO, datasheet

FIGURE_KINDS = {"noise_density": NOISE_DENSITY, "bandwidth": FREQUENCY,
                "output_data_rate": FREQUENCY, "bias_stability": ACCELERATION,
                "bias_over_temperature": ACCELERATION, "bias_tempco": ACCELERATION,
                "scale_factor_stability": RATIO, "scale_factor_over_temperature": RATIO,
                "scale_factor_tempco": RATIO, "scale_factor_nonlinearity": RATIO,
                "cross_axis": RATIO}
MOST = {NOISE_DENSITY: 1.0, FREQUENCY: 1e9, ACCELERATION: 1e6, RATIO: 1.0}
"""The largest figure a datasheet may give, by kind (SI: 0.1 g/√Hz, 1 GHz, about 100,000 g,
100 %): past it a figure is a typing slip (a unit left out), not a part."""
MOST_RANGE = 1e7
"""The largest full-scale range taken (m/s², about a million g)."""
LINE_KINDS = {"noise_density": NOISE_DENSITY, "bandwidth": FREQUENCY,
              "bias": ACCELERATION, "scale_factor": RATIO}
"""The kind of each line a user may state a value for (``assumed``, ``--assume``)."""
REQUIRED = ("name", "axes", "ranges", "source")
TEXTS = ("package", "blank", "currency", "kind", "maker", "revision")


def builtin_catalogue() -> Path:
    """The path of the catalogue shipped with the package."""
    return Path(str(resources.files("gfimu_design.io") / "catalogue" / "accelerometers.toml"))


def _figure(raw, field: str) -> Figure:
    if not isinstance(raw, dict) or set(raw) - {"value", "spec", "note"} or "value" not in raw:
        raise InputError(field, "a table { value = \"…\", spec = \"…\", note = \"…\" }", raw)
    spec = raw.get("spec", "unstated")
    if spec not in SPECS:
        raise InputError(f"{field}.spec", f"one of {', '.join(SPECS)}", spec)
    kind = FIGURE_KINDS[field.rpartition(".")[2]]
    value = quantity(raw["value"], f"{field}.value", kind, _within(MOST[kind], kind))
    return Figure(value, spec, str(raw.get("note", "")))


def _within(most: float, kind):
    """The check of a figure: positive, and at most ``most`` (no part gives more)."""
    shown = datasheet(most, kind) or f"{most:g} {kind.si_unit}"
    return lambda value, field: at_most(positive(value, field), field, most, shown)


def _part(raw: dict, field: str) -> Part:
    if not isinstance(raw, dict):
        raise InputError(field, "a table of name, axes, ranges, source and figures", raw)
    known = {*REQUIRED, *TEXTS, *FIGURES, "price", "assumed"}
    for key in raw:
        if key not in known:
            raise InputError(f"{field}.{key}", f"a key among {', '.join(sorted(known))}", key)
    for key in REQUIRED:
        if key not in raw:
            raise InputError(f"{field}.{key}", "a value (it is required)")
    axes, ranges = raw["axes"], raw["ranges"]
    if not (isinstance(axes, int) and not isinstance(axes, bool) and 1 <= axes <= 3):
        raise InputError(f"{field}.axes", "1, 2 or 3", axes)
    if not (isinstance(ranges, list) and ranges):
        raise InputError(f"{field}.ranges", "a list of full-scale ranges, e.g. [\"2 g\"]",
                         ranges)
    for key in ("name", "source", *(text for text in TEXTS if text != "currency")):
        if key in raw and not (isinstance(raw[key], str) and raw[key].strip()):
            raise InputError(f"{field}.{key}", "a non-empty text", raw[key])
    full_scale = tuple(quantity(r, f"{field}.ranges", ACCELERATION,
                                _within(MOST_RANGE, ACCELERATION)) for r in ranges)
    figures = {key: _figure(raw[key], f"{field}.{key}") for key in FIGURES if key in raw}
    stated = raw.get("assumed", {})
    if not isinstance(stated, dict):
        raise InputError(f"{field}.assumed", "a table of lines, e.g. { bias = \"1 mg\" }",
                         stated)
    assumed = {line: assumption(line, text, f"{field}.assumed.{line}")
               for line, text in stated.items()}
    return Part(raw["name"], axes, full_scale, raw["source"], figures,
                raw.get("package", ""), raw.get("blank", ""), *_price(raw, field),
                assumed=assumed, kind=raw.get("kind", ""), maker=raw.get("maker", ""),
                revision=raw.get("revision", ""))


def assumption(line: str, text, field: str) -> Figure:
    """A value the user states for ``line`` of a part (spec ``assumed``), or InputError."""
    if line not in ASSUMABLE:
        raise InputError(field, f"a line among {', '.join(ASSUMABLE)}", line)
    return Figure(quantity(text, field, LINE_KINDS[line], positive), ASSUMED,
                  "stated by the user, not the datasheet")


def with_assumptions(parts: list[Part], stated: list[str]) -> list[Part]:
    """``parts`` with the values of ``--assume PART:LINE=Q`` options (``stated``) put in; a
    part name no catalogue has, or a malformed option, is refused naming it."""
    by_name = {part.name: part for part in parts}
    assumed: dict[str, dict[str, Figure]] = {}
    for text in stated:
        name, _, rest = text.rpartition(":")
        line, equals, value = rest.partition("=")
        if not name or not equals:
            raise InputError("assume", "PART:LINE=VALUE, e.g. 'ST IIS3DWB:bias=1 mg'", text,
                             "--assume")
        if name not in by_name:
            raise InputError("assume", "a part name of the catalogues (as `parts` lists it)",
                             name, "--assume")
        assumed.setdefault(name, {})[line.strip()] = assumption(line.strip(), value.strip(),
                                                                "--assume")
    return [replace(part, assumed={**part.assumed, **assumed[part.name]})
            if part.name in assumed else part for part in parts]


def _price(raw: dict, field: str) -> tuple[float | None, str]:
    """(price of one package, its currency) of a part, (None, "") where none is given."""
    if "price" not in raw:
        if "currency" in raw:
            raise InputError(f"{field}.price", "a price beside the currency", None)
        return None, ""
    price = raw["price"]
    if isinstance(price, bool) or not isinstance(price, (int, float)) or not price > 0 \
            or price == float("inf"):
        raise InputError(f"{field}.price", "a positive number (one package, in the "
                                           "currency given)", price)
    currency = raw.get("currency")
    if not (isinstance(currency, str) and re.fullmatch(r"\s*[A-Za-z]{3}\s*", currency)):
        raise InputError(f"{field}.currency", "a currency beside the price, as its ISO 4217 "
                                              "code ('EUR', 'USD', 'JPY')", currency)
    return float(price), currency.strip().upper()  # 'eur' and 'EUR' are one currency


def load_catalogue(path: str | Path) -> list[Part]:
    """The parts of one catalogue file, or InputError naming the file, line and key."""
    data = load_toml(path)
    if set(data) != {"part"} or not isinstance(data["part"], list):
        raise InputError("part", "a catalogue of [[part]] tables and nothing else",
                         ", ".join(data) or "an empty file", str(path))
    return read_entries(path, data["part"], "part", _part)


def load_catalogues(paths=(), builtin: bool = True) -> list[Part]:
    """The built-in catalogue (unless ``builtin`` is false) and the files ``paths``; a name
    that two parts share is refused."""
    files = ([builtin_catalogue()] if builtin else []) + [Path(p) for p in paths]
    parts: list[Part] = []
    seen: dict[str, str] = {}
    for path in files:
        for part in load_catalogue(path):
            if part.name in seen:
                raise InputError("part.name", f"a name not already in {seen[part.name]}",
                                 part.name, str(path))
            seen[part.name] = str(path)
            parts.append(part)
    return parts
