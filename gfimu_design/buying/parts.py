"""Real parts checked against a requirement sheet, and the allocation re-solved around each.

A :class:`Part` holds a datasheet's figures (SI, each with its spec type). Against one design
point's sheet (an allocation row and :class:`~.purchase.PurchaseTerms`) every part is
checked line by line:

``range``
    the smallest of its ranges that covers the measurement range F∥·(1 + headroom);
``noise_density``
    its density against the sheet's;
``bandwidth``
    its bandwidth (or, where only an output data rate is given, half that rate, Nyquist)
    against the noise bandwidth B;
``bias``
    what calibration cannot remove: its bias stability (lifetime drift, repeatability) plus
    its temperature drift over the user's range — the tempco times half the span (one
    calibration in the middle of the range, no temperature compensation) where a tempco is
    given, else the datasheet's drift over temperature — against the sheet's bias;
``scale_factor``
    likewise its scale-factor stability plus temperature drift, plus its nonlinearity (a
    fraction of full scale) as a scale-factor error at F∥: ``nonlinearity·range/F∥``.

A line with no datasheet figure is ``not given``: neither passed nor failed, and never
filled in. A value the user states for a line (``Part.assumed``: ``--assume PART:LINE=Q``, or
``assumed`` in a catalogue file) stands in for the datasheet there, and the line is listed in
``assumed`` wherever the part's verdict goes. A part ``meets`` the sheet when every line is
given (by the datasheet or the user) and passes. Then, for every part whose range and
bandwidth fit, the allocation is re-solved with its figures fixed (noise density, and the
bias and scale factor above where given): what calibration and assembly must reach around
that part (cross-axis, ε, η), and, for each line not given, what the part would need to
give (``needs``: the re-solved sheet's value; "ask the vendor"), or why none can. Rows are
ranked: parts that meet the sheet, then feasible re-allocations by cost, then the rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..derivation.allocation import allocate
from ..derivation.choices import ACCEPTED
from ..derivation.design_points import Designs
from ..derivation.tolerances import TOLERANCE_KEYS, TOLERANCES, Tolerance, resolve
from .calibration import Routes
from .purchase import PurchaseTerms, measurement_range
from .remedies import smallest_lever_arm, smallest_rate_error

SPECS = ("max", "typ", "3sigma", "rms", "residual", "setting", "unstated")
"""Spec types of a datasheet figure: a guaranteed ``max``, a ``typ`` (not guaranteed), a
``3sigma`` limit, an ``rms`` (1σ) figure, a ``residual`` after the maker's compensation
model, a selectable ``setting``, or ``unstated`` (the copy does not say)."""
ASSUMED = "assumed"
"""The spec of a value the user states for a line the datasheet does not back."""

FIGURES = ("noise_density", "bandwidth", "output_data_rate", "bias_stability",
           "bias_over_temperature", "bias_tempco", "scale_factor_stability",
           "scale_factor_over_temperature", "scale_factor_tempco",
           "scale_factor_nonlinearity", "cross_axis")
"""Figures a part may give (all optional); ``*_tempco`` are per °C."""

LINES = ("range", "noise_density", "bandwidth", "bias", "scale_factor")
ASSUMABLE = LINES[1:]
"""Sheet lines a user may state a value for where the datasheet gives none (not the range:
a part's ranges are always given)."""
LINE_KEYS = {"noise_density": "noise_density_m_s2_per_rthz", "bandwidth": "noise_bandwidth_hz",
             "bias": "bias_m_s2", "scale_factor": "scale_factor"}
"""The SI key of each line a part may leave blank (``needs_<key>`` in a flat row)."""
FIXED_BY_PART = {"noise_density": "noise_density", "bias": "bias",
                 "scale_factor": "scale_factor"}
"""Sheet lines a part fixes in the re-allocation (line -> tolerance)."""


@dataclass(frozen=True)
class Figure:
    """One datasheet figure: its SI value, spec type and a note (the datasheet's words)."""

    value: float
    spec: str
    note: str = ""


@dataclass(frozen=True)
class Part:
    """An accelerometer part: its ranges (m/s², full scale), figures and source (its
    ``maker`` and the datasheet ``revision`` read, where the catalogue says), and the price
    of one package where the user gives it (in ``currency``; none is invented)."""

    name: str
    axes: int
    ranges: tuple[float, ...]
    source: str
    figures: dict[str, Figure] = field(default_factory=dict)
    package: str = ""
    blank: str = ""
    price: float | None = None
    currency: str = ""
    assumed: dict[str, Figure] = field(default_factory=dict)
    kind: str = ""
    maker: str = ""
    revision: str = ""

    def figure(self, name: str) -> Figure | None:
        """Figure ``name``, or None where the datasheet gives none."""
        return self.figures.get(name)


def _sum(*figures: Figure | None) -> Figure | None:
    """The sum of the given figures (None if none is given); its spec the least sure."""
    given = [f for f in figures if f is not None]
    if not given:
        return None
    specs = {f.spec for f in given}
    spec = next((s for s in ("unstated", "typ", "rms", "residual", "3sigma", "setting", "max")
                 if s in specs), "unstated")
    return Figure(sum(f.value for f in given), spec, " + ".join(f.note for f in given if f.note))


def _drift(part: Part, quantity: str, span_c: float) -> Figure | None:
    """Stability plus temperature drift of ``quantity`` (bias or scale_factor); a tempco over
    a span of 0 °C (one temperature) drifts nothing, and says nothing of the residual: not a
    figure then."""
    tempco = part.figure(f"{quantity}_tempco")
    if tempco is not None and span_c > 0:
        temperature: Figure | None = Figure(tempco.value * span_c / 2.0, tempco.spec,
                                            f"tempco × {span_c / 2:g} °C")
    else:
        temperature = None if tempco is not None else part.figure(
            f"{quantity}_over_temperature")
    return _sum(part.figure(f"{quantity}_stability"), temperature)


def residuals(part: Part, force_parallel: float, range_: float | None,
              terms: PurchaseTerms) -> dict[str, Figure | None]:
    """The part's figures for each sheet line that a datasheet can answer (None: not given),
    a value the user states (``part.assumed``, spec ``assumed``) in place of the datasheet's."""
    bandwidth = part.figure("bandwidth")
    rate = part.figure("output_data_rate")
    if bandwidth is None and rate is not None:
        bandwidth = Figure(rate.value / 2.0, rate.spec, "half the output data rate")
    scale = _drift(part, "scale_factor", terms.temperature_span_c)
    nonlinearity = part.figure("scale_factor_nonlinearity")
    if nonlinearity is not None and range_ is not None:
        scale = _sum(scale, Figure(nonlinearity.value * range_ / force_parallel,
                                   nonlinearity.spec, "nonlinearity at F∥"))
    given = {"noise_density": part.figure("noise_density"), "bandwidth": bandwidth,
             "bias": _drift(part, "bias", terms.temperature_span_c), "scale_factor": scale}
    return {**given, **part.assumed}


def _line(name: str, required: float, offered: Figure | None, larger_is_better: bool) -> dict:
    """One checked line: what the sheet requires, what the part offers, the margin."""
    if offered is None or not math.isfinite(required):  # not given, or no sheet line
        return {"line": name, "required_si": required if math.isfinite(required) else None,
                "part_si": None if offered is None else offered.value,
                "spec": None if offered is None else offered.spec, "margin": None,
                "passes": None}
    if larger_is_better:
        margin = offered.value / required
    else:  # a part that leaves no residual at all (no drift over a span of 0 °C) has room
        margin = required / offered.value if offered.value > 0 else math.inf
    return {"line": name, "required_si": required, "part_si": offered.value,
            "spec": offered.spec, "margin": margin, "passes": bool(margin >= 1.0)}


def check(part: Part, row, designs: Designs, terms: PurchaseTerms) -> dict:
    """``part`` against the sheet of allocation ``row`` (one point of ``designs``): each
    line with its margin (≥ 1 passes), ``meets`` (every line given and passing),
    ``failing``, ``not_given`` and ``assumed`` (the lines the user stated)."""
    force_parallel = float(row["force_parallel_m_s2"])
    needed = float(measurement_range(force_parallel, terms.range_headroom))
    covering = [r for r in sorted(part.ranges) if r >= needed]
    range_ = covering[0] if covering else max(part.ranges)
    figures = residuals(part, force_parallel, range_, terms)
    lines = [_line("range", needed, Figure(range_, "setting"), True),
             _line("noise_density", float(row["noise_density_m_s2_per_rthz"]),
                   figures["noise_density"], False),
             _line("bandwidth", designs.noise.bandwidth_hz, figures["bandwidth"], True),
             _line("bias", float(row["bias_m_s2"]), figures["bias"], False),
             _line("scale_factor", float(row["scale_factor"]), figures["scale_factor"], False)]
    failing = [line["line"] for line in lines if line["passes"] is False]
    not_given = [line["line"] for line in lines if line["part_si"] is None]
    return {"part": part.name, "meets": not failing and not not_given,
            "failing": failing, "not_given": not_given, "assumed": sorted(part.assumed),
            "source": part.source,
            "axes": part.axes, "range_m_s2": range_, "lines": lines,
            "fixed": {FIXED_BY_PART[name]: figure.value for name in FIXED_BY_PART
                      if (figure := figures[name]) is not None},
            **production_specs(figures)}


YIELD_SPECS = {"max": "max", "3sigma": "3sigma"}
"""The production spec (:mod:`.production`) a datasheet figure's spec type means: a
guaranteed ``max`` a maximum, a ``3sigma`` limit a ±3σ one; the others (typ, rms, residual,
unstated, assumed) are no limit of the spread, and are said so, not mapped."""


def production_specs(figures: dict[str, Figure | None]) -> dict:
    """What the part's bias and scale-factor figures mean for the yield grade:
    ``yield_model`` (the ``--yield-model`` their spec types give, the default ±3σ where a
    figure is no limit) and ``yield_model_basis`` (per line, what it stands on)."""
    items, basis = ["normal"], []
    for line in ("bias", "scale_factor"):
        figure = figures.get(line)
        if figure is None:
            continue
        spec = YIELD_SPECS.get(figure.spec)
        if spec is not None and spec != "3sigma":
            items.append(f"{line}={spec}")
        basis.append(f"{line.replace('_', ' ')}: {figure.spec}" + (
            "" if spec else " (no limit of the spread: taken as a ±3σ limit, an assumption)"))
    return {"yield_model": ", ".join(items), "yield_model_basis": "; ".join(basis)}


def fixed_tolerances(tolerances: dict[str, Tolerance] | None, fixed: dict[str, float]
                     ) -> dict[str, Tolerance]:
    """``tolerances`` with the part's figures fixed (the technology limits widened to hold
    them: a part's figure is what it is)."""
    merged = resolve(tolerances)
    for name, value in fixed.items():
        tol = merged[name]
        merged[name] = replace(tol, fixed=value, lower=min(tol.lower, value),
                               upper=max(tol.upper, value))
    return merged


def reallocation_summary(row) -> dict:
    """What a re-allocation around a part gives: status, reason, the tolerances, the cost."""
    summary = {"status": row["status"], "reason": row["reason"]}
    for name in TOLERANCES:
        value = row[TOLERANCE_KEYS[name]]
        summary[TOLERANCE_KEYS[name]] = None if value is None or math.isnan(value) else value
    summary["cost"] = None if math.isnan(row["cost"]) else float(row["cost"])
    return summary


def unsolved_because(checked: dict) -> str:
    """Why a checked part's re-allocation is not solved: its range or bandwidth fails (""
    where it is solved)."""
    passes = {line["line"]: line["passes"] for line in checked["lines"]}
    failing = [name for name in ("range", "bandwidth") if passes[name] is False]
    if failing:
        return f"not solved: {' and '.join(failing)} {'fails' if len(failing) == 1 else 'fail'}"
    return ""


def needs(checked: dict, designs: Designs) -> dict[str, float]:
    """What a part would have to give on each line its datasheet does not (SI, by line): the
    noise bandwidth B, and the re-solved sheet's noise density, bias and scale factor around
    the figures it does give; {} where that sheet is not feasible (no value would do)."""
    again = checked.get("reallocation") or {}
    if again.get("status") not in ACCEPTED:
        return {}
    return {line: designs.noise.bandwidth_hz if line == "bandwidth"
            else again[TOLERANCE_KEYS[line]] for line in checked["not_given"]}


def rank_key(checked: dict):
    """Sort key: parts that meet the sheet; then the usable ones (re-allocated, every line
    given); then feasible re-allocations that need a figure the datasheet does not give; then
    the other parts re-solved; then the rest — within each, those whose datasheet gives the
    most lines first, by cost, by name."""
    again = checked.get("reallocation") or {}
    feasible = again.get("status") in ACCEPTED
    return (not checked["meets"], not checked["usable"], not feasible, not again,
            len(checked["not_given"]),
            again.get("cost") or math.inf, checked["part"])


PART_KEYS = ("part", "verdict", "reason", "meets", "usable", "assumed", "needs",
             "yield_model", "yield_model_basis", "best_rate_error_rad_s",
             "lever_arm_min_m", "misalignment_tol_rad", "position_tol_m",
             "scale_factor_residual", "cross_axis_residual", "calibration_route",
             "calibration_reason", "certified_upper_rad_s", "margin", "axes", "range_m_s2",
             "source")
"""The keys of a checked part's row, first (a JSON contract: ``part``, ``meets``, ``usable``,
``best_rate_error_rad_s``, ``lever_arm_min_m``, ``misalignment_tol_rad``,
``position_tol_m``, ``verdict``, ``reason``, ``source``; ``assumed`` the lines the user
stated, not the datasheet; ``needs`` what the part must give on each line its datasheet
does not, SI by line; ``yield_model`` the ``--yield-model`` its figures' spec types mean,
``yield_model_basis`` what that stands on; for a usable part, ``calibration_route``,
``certified_upper_rad_s`` and ``margin`` are its design's, as ``choose`` gives them:
:func:`gfimu_design.buying.design.part_design`)."""


def flat_row(checked: dict) -> dict:
    """A checked part as one flat row (a table or CSV): PART_KEYS (those it has), lists
    joined, each line's margin and the re-allocation's values under ``reallocation_*``."""
    row = {key: checked[key] for key in PART_KEYS if key in checked and key != "needs"}
    row["assumed"] = "; ".join(checked["assumed"])
    row.update({f"needs_{LINE_KEYS[line]}": value
                for line, value in checked.get("needs", {}).items()})
    row["failing"] = "; ".join(checked["failing"])
    row["not_given"] = "; ".join(checked["not_given"])
    row.update({f"{line['line']}_margin": line["margin"] for line in checked["lines"]})
    again = checked["reallocation"] or {}
    row["reallocation_status"] = again.get("status", unsolved_because(checked))
    row.update({f"reallocation_{key}": again.get(key)
                for key in (*TOLERANCE_KEYS.values(), "cost", "reason")})
    return row


def calibration_needs(checked: dict, sheet) -> dict:
    """What calibration and assembly must reach with the part (SI; None where nothing
    says): ε and η of its re-allocation where solved, else of the sheet where the part meets
    it as bought; the residual scale factor where the datasheet gives none (calibration
    sets it), and the residual cross-axis (no part fixes it)."""
    again = checked.get("reallocation") or {}
    if again.get("status") in ACCEPTED:
        source = again
    elif checked["meets"]:
        source = {key: float(sheet[key]) for key in TOLERANCE_KEYS.values()}
    else:
        source = {}
    needs = {key: source.get(TOLERANCE_KEYS[name])
             for key, name in (("misalignment_tol_rad", "misalignment"),
                               ("position_tol_m", "position"))}
    needs["scale_factor_residual"] = (None if "scale_factor" in checked["fixed"]
                                      else source.get(TOLERANCE_KEYS["scale_factor"]))
    needs["cross_axis_residual"] = source.get(TOLERANCE_KEYS["cross_axis"])
    return needs


def what_it_reaches(designs: Designs, tolerances: dict[str, Tolerance], checked: dict) -> dict:
    """With the part's figures fixed, at this design, certified (the joint grade's search,
    whatever grade the sheet is in): the smallest Δω* it reaches (``best_rate_error_rad_s``)
    and its smallest feasible lever arm (``lever_arm_min_m``; above the given one where it
    cannot meet Δω* there), where its range and bandwidth fit and every line of the rate
    error is given (by its datasheet or the user: a figure nobody gave is never taken at its
    best); None
    elsewhere, and for a root-sum-square request (no worst case to certify)."""
    unknown = set(checked["not_given"]) - {"bandwidth"}  # lines that enter the rate error
    if unsolved_because(checked) or unknown or designs.combination != "worst":
        return {"best_rate_error_rad_s": None, "lever_arm_min_m": None}
    fixed = fixed_tolerances(tolerances, checked["fixed"])
    joint = replace(designs, bound="joint")
    best = smallest_rate_error(joint, fixed)
    feasible = best <= float(designs.rate_error[0])
    lever_arm, _ = smallest_lever_arm(joint, fixed, feasible=feasible)
    return {"best_rate_error_rad_s": best, "lever_arm_min_m": lever_arm}


def check_parts(designs: Designs, tolerances: dict[str, Tolerance] | None,
                terms: PurchaseTerms, parts: list[Part], routes: Routes | None = None):
    """The sheet of ``designs`` (one point) and every part checked against it, ranked, each
    that fits with its re-allocation (``reallocation``: status, reason, tolerances, cost),
    what it reaches (:func:`what_it_reaches`), what calibration must reach with it
    (:func:`calibration_needs`), ``needs`` (:func:`needs`), ``usable`` (every line given, and
    it meets the sheet, as bought or re-allocated) and, given ``routes``, the calibration
    route those needs call for."""
    tolerances = resolve(tolerances)
    sheet = allocate(designs, tolerances).iloc[0]
    solved = sheet["status"] in ACCEPTED
    results = []
    for part in parts:
        checked = check(part, sheet, designs, terms)
        if not solved:  # no sheet to check against: the re-allocation alone answers
            checked.update(meets=False, failing=[*checked["failing"],
                                                 f"no sheet ({sheet['status']})"])
        checked["reallocation"] = None
        if not unsolved_because(checked):  # a part that fixes nothing has the sheet itself
            again = allocate(designs, fixed_tolerances(tolerances, checked["fixed"])).iloc[0] \
                if checked["fixed"] else sheet
            checked["reallocation"] = reallocation_summary(again)
        checked["needs"] = needs(checked, designs)
        checked["usable"] = checked["meets"] or (not checked["not_given"] and (
            checked["reallocation"] or {}).get("status") in ACCEPTED)
        checked.update(what_it_reaches(designs, tolerances, checked))
        checked.update(calibration_needs(checked, sheet))
        if routes is not None:
            checked.update(routes.route_for(*(
                math.nan if checked[key] is None else checked[key]
                for key in ("misalignment_tol_rad", "position_tol_m"))))
        results.append(checked)
    return sheet, sorted(results, key=rank_key)
