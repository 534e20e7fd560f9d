"""The buyer's verdict on each checked catalogue part, in words read without a legend.

From a part checked by :func:`gfimu_design.buying.parts.check_parts`, ``verdict`` is one
line: ``meets as bought``; ``meets after calibration to ε …, η …`` (the re-allocation around
its figures is feasible); ``cannot: range 528 g needed, part has 200 g`` (or its bandwidth,
or the smallest Δω* it reaches here, and the lever arm at which it would); ``cannot tell:
needs bias ≤ 0.26 mg, scale factor ≤ 66 ppm (not in its datasheet: ask the vendor)`` (a line
the sheet needs that the datasheet does not give: never filled in), or ``cannot tell: the
re-allocation failed``. ``reason`` says why whenever it cannot, where it meets only after
calibration which lines it fails as bought and the calibration route its ε and η call for,
and which lines the user stated in place of the datasheet (``assumed``).
"""

from __future__ import annotations

from ..buying.calibration import Routes
from ..buying.design import part_design
from ..buying.parts import check_parts, unsolved_because
from ..derivation.choices import ACCEPTED
from ..derivation.tolerances import resolve
from .calibration_routes import load_routes
from .fields import FREQUENCY
from .units import ACCELERATION, ANGLE, ANGULAR_RATE, LENGTH, NOISE_DENSITY, RATIO, datasheet

LINE_KINDS = {"range": ACCELERATION, "noise_density": NOISE_DENSITY, "bandwidth": FREQUENCY,
              "bias": ACCELERATION, "scale_factor": RATIO}
LINE_LABELS = {"range": "range", "noise_density": "noise density", "bandwidth": "bandwidth",
               "bias": "bias", "scale_factor": "scale factor"}


def _value(value: float, kind) -> str:
    return datasheet(value, kind, 3) if kind is not FREQUENCY else f"{value:.3g} Hz"


def _lines(checked: dict) -> dict:
    return {line["line"]: line for line in checked["lines"]}


def _fails(checked: dict) -> str:
    """The lines it fails as bought, each: what it offers against what the sheet needs."""
    lines = _lines(checked)
    words = []
    for name in checked["failing"]:
        if name not in lines:  # "no sheet (…)"
            words.append(name)
            continue
        line, kind = lines[name], LINE_KINDS[name]
        words.append(f"{LINE_LABELS[name]} {_value(line['part_si'], kind)} against "
                     f"{_value(line['required_si'], kind)} ({line['margin']:.2g}×)")
    words += [f"{LINE_LABELS[name]} not given" for name in checked["not_given"]]
    return "; ".join(words)


def needs_text(needs: dict) -> str:
    """What a part must give on the lines its datasheet does not ("bias ≤ 0.26 mg")."""
    return ", ".join(f"{LINE_LABELS[line]} {'≥' if line == 'bandwidth' else '≤'} "
                     f"{_value(value, LINE_KINDS[line])}" for line, value in needs.items())


def _assumed(checked: dict) -> str:
    """The lines the user stated in place of the datasheet, with the values taken."""
    lines = _lines(checked)
    return "; ".join(f"{LINE_LABELS[name]} {_value(lines[name]['part_si'], LINE_KINDS[name])}"
                     " assumed (stated by you, not the datasheet)"
                     for name in checked.get("assumed", ()))


def _calibration(checked: dict) -> str:
    route = checked.get("calibration_route")
    if route:
        return f"calibration: {route} ({checked['calibration_reason']})"
    reason = checked.get("calibration_reason")
    return f"calibration: no route in the table reaches it ({reason})" if reason else ""


def _cannot(checked: dict, rate_error: float, lever_arm_given: float) -> tuple[str, str]:
    lines = _lines(checked)
    for name in ("range", "bandwidth"):
        line = lines[name]
        if line["passes"] is False:
            kind = LINE_KINDS[name]
            return (f"cannot: {LINE_LABELS[name]} {_value(line['required_si'], kind)} needed, "
                    f"part has {_value(line['part_si'], kind)}", _fails(checked))
    again = checked.get("reallocation") or {}
    if again.get("status") not in (None, "infeasible"):
        return (f"cannot tell: the re-allocation around it failed ({again['status']})",
                again.get("reason") or "")
    best, lever_arm = checked.get("best_rate_error_rad_s"), checked.get("lever_arm_min_m")
    verdict = "cannot here"
    unknown = [LINE_LABELS[name] for name in checked["not_given"] if name != "bandwidth"]
    if unknown:
        verdict += (f" (even were its {' and '.join(unknown)}, not in its datasheet, the best "
                    "technology reaches)")
    if best is not None:
        verdict += (f": the smallest Δω* it reaches is {_value(best, ANGULAR_RATE)} "
                    f"(asked {_value(rate_error, ANGULAR_RATE)})")
    if lever_arm is not None:
        verdict += (f"; it would at a lever arm of {_value(lever_arm, LENGTH)} (this design "
                    f"has {_value(lever_arm_given, LENGTH)})")
    return verdict, "; ".join(filter(None, [again.get("reason"), _fails(checked)]))


def verdict(checked: dict, rate_error: float, lever_arm: float) -> dict:
    """``verdict`` and ``reason`` of a checked part (module docstring), at a design point of
    Δω* ``rate_error`` (rad/s) and lever arm ``lever_arm`` (m: with a housing, the largest
    it holds)."""
    found = _verdict(checked, rate_error, lever_arm)
    found["reason"] = "; ".join(filter(None, [found["reason"], _assumed(checked)]))
    return found


def _verdict(checked: dict, rate_error: float, lever_arm: float) -> dict:
    if checked["meets"]:
        margins = [(line["margin"], LINE_LABELS[line["line"]]) for line in checked["lines"]
                   if line["margin"] is not None]
        smallest = min(margins)
        return {"verdict": "meets as bought",
                "reason": "; ".join(filter(None, [
                    f"every line passes (the smallest margin {smallest[0]:.3g}× on "
                    f"{smallest[1]})", _calibration(checked)]))}
    if not unsolved_because(checked) and (checked.get("reallocation") or {}).get(
            "status") in ACCEPTED:
        reach = ", ".join(f"{symbol} ≤ {_value(checked[key], kind)}" for symbol, key, kind in (
            ("ε", "misalignment_tol_rad", ANGLE), ("η", "position_tol_m", LENGTH)))
        if checked["not_given"]:
            return {"verdict": f"cannot tell: needs {needs_text(checked['needs'])} (not in its "
                               "datasheet: ask the vendor)",
                    "reason": "; ".join(filter(None, [
                        f"with those, it meets after calibration to {reach}",
                        _calibration(checked)]))}
        return {"verdict": _meets_after(checked, reach, rate_error),
                "reason": "; ".join(filter(None, [f"as bought: {_fails(checked)}",
                                                  _calibration(checked)]))}
    text, reason = _cannot(checked, rate_error, lever_arm)
    return {"verdict": text, "reason": reason}


def _meets_after(checked: dict, reach: str, rate_error: float) -> str:
    """The verdict of a part that meets its sheet re-allocated: with the route of its design,
    what the route reaches, and the certified bound where one certifies it (as ``choose``
    says it)."""
    route = checked.get("certified_upper_rad_s") and checked.get("calibration_route")
    if not route:
        return f"meets after calibration to {reach}"
    reaches = (f"ε ≤ {_value(checked['route_misalignment_rad'], ANGLE)}, η ≤ "
               f"{_value(checked['route_position_m'], LENGTH)}")
    return (f"meets after calibration on {route} to {reaches} (the unit accepted up to "
            f"{reach}): certified {_value(checked['certified_upper_rad_s'], ANGULAR_RATE)} "
            f"against {_value(rate_error, ANGULAR_RATE)} (margin {checked['margin']:.3g})")


def judge_parts(designs, tolerances, terms, parts, routes: Routes | None = None):
    """The sheet of the one point ``designs`` and every part checked against it
    (:func:`~gfimu_design.buying.parts.check_parts`, with ``routes``, the built-in ones
    unless given), each with its ``verdict`` and ``reason``; a usable part with its design
    as ``choose`` makes it (:func:`~gfimu_design.buying.design.part_design`: the least
    demanding route that certifies it, its sheet's ε and η, the certified bound), so that
    both commands give one route, verdict and certified value for it."""
    routes = routes or load_routes()
    sheet, checked = check_parts(designs, tolerances, terms, parts, routes)
    checked = [{**part, **part_design(part, designs, resolve(tolerances), routes)}
               if part["usable"] else part for part in checked]
    at = float(designs.rate_error[0]), float(designs.lever_arm[0])
    return sheet, [{**part, **verdict(part, *at)} for part in checked]


def flat_designs(table):
    """A table of ``choose`` designs as a report or CSV shows it: ``assumed`` joined, and
    ``needs`` (designs listed apart) in words, datasheet units."""
    flat = table.assign(assumed=["; ".join(lines) for lines in table["assumed"]])
    if "needs" in flat.columns:
        flat["needs"] = [needs_text(needs) for needs in flat["needs"]]
    return flat

