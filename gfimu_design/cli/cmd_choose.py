"""The ``choose`` command: over the catalogue's parts × the built-in layouts × lever arms that
fit the housing × calibration routes, the complete designs certified to meet Δω*, ranked,
with their Pareto front (:mod:`gfimu_design.buying.design_choice`)."""

from __future__ import annotations

from ..errors import EXIT_INFEASIBLE, InputError
from .options import Command, refuse_unused
from .output import Output, plain
from .request_options import (
    add_catalogue,
    add_purchase,
    add_report,
    add_request,
    calibration_routes,
    catalogue,
    check_report,
    housing_of,
    in_typed_units,
    purchase_terms,
    request,
    typed_inputs,
)

CHOICE_TABLE_KEYS = ["part", "layout", "accelerometers", "packages", "parts_cost", "lever_arm_m",
                     "housing", "calibration_route", "misalignment_tol_rad", "position_tol_m",
                     "certified_upper_rad_s", "margin", "assumed", "pareto"]
APART_TABLE_KEYS = ["part", "layout", "lever_arm_m", "calibration_route", "needs_text",
                    "certified_upper_rad_s"]
APART_TITLE = ("Designs that would meet Δω* if the part gives what its datasheet does not "
               "(not ranked: ask the vendor, or state a value with --assume)")


def _closest_text(closest: dict | None) -> str:
    from ..io.units import ANGULAR_RATE, LENGTH, datasheet

    if closest is None:
        return ("no part whose datasheet gives its noise, bias and scale factor fits any "
                "layout here (range, bandwidth)")
    return (f"the closest, {closest['part']} on {closest['layout']} at "
            f"{datasheet(closest['lever_arm_m'], LENGTH, 3)} with {closest['calibration_route']}"
            f", is certified ≤ {datasheet(closest['certified_upper_rad_s'], ANGULAR_RATE, 3)}"
            + (f" (it reached {datasheet(closest['reached_rad_s'], ANGULAR_RATE, 3)})"
               if "reached_rad_s" in closest else ""))


def _apart_rows(table) -> list[dict]:
    """The designs listed apart, JSON-ready, each with its needs in words (``needs_text``)."""
    from ..io.part_verdicts import needs_text

    return [{**{key: plain(value) for key, value in row.items()},
             "needs_text": needs_text(row["needs"])} for row in table.to_dict("records")]


def _assumptions(tolerances) -> str:
    """What every candidate takes that no datasheet or route gives: the cross-axis residual
    after calibration, at its technology limit."""
    from ..derivation.tolerances import resolve
    from ..io.units import RATIO, datasheet

    limit = resolve(tolerances)["cross_axis"]
    value = limit.fixed if limit.fixed is not None else limit.lower
    return (f"cross-axis residual after calibration taken as {datasheet(value, RATIO, 3)} "
            "(its technology limit, or --fix cross_axis): no datasheet or route gives it; "
            "each part's other lines are its datasheet's unless listed under assumed")


def infeasible_text(searched: dict, record: dict) -> str:
    """Why no design is ranked: none meets Δω*, or none backed by its datasheet does; the
    closest and what would change that, each alone."""
    apart = len(searched["needing_figures"])
    text = "infeasible: no design meets Δω*"
    if apart:
        text = (f"infeasible: no design backed by its datasheet meets Δω*; {apart} would if "
                "their part gives what its datasheet does not (listed apart: ask the vendor, "
                "or state a value with --assume)")
    text = f"{text}; {_closest_text(searched['closest'])}"
    works = [change for change in record.get("changes", ()) if change["value_si"] is not None]
    if works:
        text += "; what would work, each alone: " + "; ".join(
            change["text"] for change in works)
    return text


def what_to_change(args, searched, designs, tolerances, terms, parts, routes, box,
                   shapes, shares=None) -> dict:
    """Where no design is ranked: the certified bound of the closest real design and each
    single change that would make it work, in the units the user typed
    (:mod:`gfimu_design.buying.changes`); where no part's range covers the force, the
    range needed (at the lever arms ``shares`` of the largest: choose's by default)."""
    from ..buying.changes import changes, least_range_needed, range_change
    from ..buying.design import distinct_routes
    from ..derivation.tolerances import resolve
    from ..io.design_words import change_words

    closest = searched["closest"]
    if closest is not None:
        part = next(part for part in parts if part.name == closest["part"])
        route = next(route for route in distinct_routes(routes)
                     if route.name == closest["calibration_route"])
        found = changes(closest, part, route, designs, shapes[closest["layout"]],
                        resolve(tolerances), terms, routes, box)
    else:
        needed = least_range_needed(designs, shapes, box, terms, *([shares] if shares else []))
        found = [range_change(needed, parts, terms)]
    return {"closest": plain(closest), "changes": in_typed_units(change_words(found), args)}


def changes_here(args, grid, tolerances, terms, parts, routes) -> dict:
    """At the one point of ``grid`` (its layout and lever arm): where no design is
    certified there, the closest real design and each single change that would make it
    work (``closest``, ``changes``; as choose says it), else how many designs choose
    certifies there (``designs_here``) — what parts and requirements say where no part, or
    no catalogue part as bought, meets their sheet."""
    from ..buying.design_choice import LAYOUTS, choose, shapes_of

    designs, name = grid.designs(), grid.layout_name
    layouts, arrays = ((name,), {}) if name in LAYOUTS else ((), {name: designs.layout})
    table, searched = choose(designs, tolerances, terms, parts, routes, None, layouts, arrays,
                             shares=(1.0,))
    if len(table):
        return {"designs_here": len(table)}
    return what_to_change(args, searched, designs, tolerances, terms, parts, routes, None,
                          shapes_of(layouts, arrays), shares=(1.0,))


def changes_text(record: dict) -> str:
    """What :func:`changes_here` found, in words: that choose certifies designs here all the
    same, or the closest real design and each change that would work ("" where neither)."""
    if record.get("designs_here"):
        return (f"yet choose certifies {record['designs_here']} design(s) at this layout and "
                "lever arm, each with its own route: run choose")
    said = [_closest_text(record["closest"])] if record.get("closest") else []
    works = [change["text"] for change in record.get("changes", ())
             if change["value_si"] is not None]
    if works:
        said.append("what would work, each alone: " + "; ".join(works))
    return "; ".join(said)


def _layouts(args) -> tuple:
    """The built-in layouts --layouts names (all that observe the rate by default)."""
    from ..buying.design_choice import LAYOUTS

    layouts = tuple(args.layouts.split(",")) if args.layouts is not None else LAYOUTS
    if not (layouts and set(layouts) <= set(LAYOUTS) and len(set(layouts)) == len(layouts)):
        raise InputError("layouts", f"a comma-separated list among {', '.join(LAYOUTS)}, each "
                                    "once (the built-in layouts that observe the rate)",
                         args.layouts, "--layouts")
    return layouts


def _checked_request(args):
    """The request of ``choose``, refused where an option does nothing with it, and its
    output paths checked before any work: (grid, tolerances, layouts)."""
    if args.bound not in (None, "joint"):
        raise InputError("bound", "joint, or none (choose certifies every candidate in the joint "
                                  "grade; a yield sheet takes seconds a candidate: take the "
                                  "design chosen to requirements --bound yield)", args.bound,
                         "--bound")
    refuse_unused(args, ["method", "combination"], "with choose (it certifies every candidate "
                                                   "in the joint grade: a worst case, by its "
                                                   "exchange)")
    grid, tolerances, lever_arm = request(args, False)
    if lever_arm is not None:
        refuse_unused(args, ["lever_arm_range"], "with choose (it tries the lever arms)")
    layouts = _layouts(args)
    if args.out is not None:
        from ..io.output_paths import check_workbook_file

        check_workbook_file(args.out)
    check_report(args)
    return grid, tolerances, layouts


def _choose(args):
    from ..buying.design_choice import choose, shapes_of

    grid, tolerances, layouts = _checked_request(args)
    parts = catalogue(args)
    designs, terms, routes, box = grid.designs(), purchase_terms(args), calibration_routes(
        args), housing_of(args)
    arrays = {grid.layout_name: designs.layout} if "layout" in grid.settings else {}
    table, searched = choose(designs, tolerances, terms, parts, routes, box, layouts, arrays)
    record = _record(designs, searched, table, parts, layouts, arrays, tolerances, box)
    rows = [{key: plain(value) for key, value in row.items()}
            for row in table.to_dict("records")]
    ending = {}
    if not len(table):
        record.update(what_to_change(args, searched, designs, tolerances, terms, parts,
                                      routes, box, shapes_of(layouts, arrays)))
        ending = {"exit_status": EXIT_INFEASIBLE, "message": infeasible_text(searched, record)}
    tables = {"designs": table, "designs_needing_figures": searched["needing_figures"]}
    written = _written(args, {**record, "lead": ending.get("message", "")}, tables,
                       (grid, tolerances, terms, parts, routes, box, layouts, arrays))
    if written:
        ending["message"] = "; ".join(filter(None, [ending.get("message"), written]))
    apart = ("designs_needing_figures", APART_TITLE, _apart_rows(searched["needing_figures"]),
             APART_TABLE_KEYS)
    return Output(record, rows, "designs", row_keys=CHOICE_TABLE_KEYS, apart=apart,
                  detail=detail_of(record), **ending)


def detail_of(record: dict):
    """The chosen design's sheet for people; where none is ranked, what would change that
    (None where neither is)."""
    from ..io.design_words import sheet_rows

    if "design" not in record:
        return ("What would work instead, each change alone (the rest of the closest design "
                "held)", record["changes"], ["change", "text"]) if record.get("changes") else None
    return ("The chosen design's sheet: what each line asks, what the design gives, and "
            "pass/fail", sheet_rows(record["design"]), ["line", "sheet", "the design gives",
                                                       "given by", "pass/fail"])


def _record(designs, searched, table, parts, layouts, arrays, tolerances, box) -> dict:
    """The record ``choose`` prints: the buy first (where a design is ranked), what was
    searched, and in JSON the chosen design's whole record (``design``)."""
    from ..io.design_words import buy_text

    design = searched["design"]
    record: dict = {"buy": buy_text(design, box)} if design is not None else {}
    record.update({"rate_error_rad_s": float(designs.rate_error[0]),
                   "parts_considered": len(parts), "layouts": ",".join([*layouts, *arrays]),
                   "candidates_searched": searched["candidates_searched"],
                   "designs_found": len(table),
                   "pareto_designs": int(table.pareto.sum()) if len(table) else 0,
                   "designs_needing_figures": len(searched["needing_figures"]),
                   "assumptions": _assumptions(tolerances)})
    if design is not None:
        record["design"] = plain(design)
    return record


def _written(args, record: dict, tables: dict, params: tuple) -> str:
    """The chosen design's workbook (``--out``) and the report folder (``--report``)
    written, in words ("" where neither is asked)."""
    said = []
    if args.out is not None and "design" in record:
        from ..io.workbook import design_workbook_record, write_workbook

        path = write_workbook(design_workbook_record(record["design"], record["buy"]),
                              args.out, typed_inputs(args))
        said.append(f"the chosen design's sheet is in {path}")
    elif args.out is not None:
        said.append("no design is ranked: no sheet written")
    if args.report is not None:
        said.append(f"the report is in {_report(args, tables, record, *params)}")
    return "; ".join(said)


def _report(args, tables, record, grid, tolerances, terms, parts, routes, box, layouts,
            arrays):
    """The report folder of a choice, led by the buy (or, where nothing is ranked, the
    closest design and what would change that: ``record["lead"]``): the chosen design's
    sheet (where one is ranked) or the changes (where none is), its designs, as a study's
    table would be, and those listed apart (where any is) that need a figure no datasheet
    gives."""
    import pandas as pd

    from ..io.design_words import sheet_rows
    from ..io.part_verdicts import flat_designs
    from ..io.study_files import TableSpec
    from ..reporting.report_folder import write_point_report

    params = {"grid": grid, "tolerances": tolerances, "terms": terms, "parts": parts,
              "routes": routes, "housing": box, "layouts": layouts, "arrays": arrays}
    shown = {}
    if "design" in record:
        shown["design_sheet"] = pd.DataFrame(sheet_rows(record["design"]))
    if record.get("changes"):
        shown["changes"] = pd.DataFrame(record["changes"])[["change", "text", "within_limits"]]
    shown.update({name: flat_designs(table) for name, table in tables.items()
                  if name == "designs" or len(table)})
    specs = [TableSpec(name, "choose", params) for name in shown]
    return write_point_report("choose", "Designs to order", specs, args.report, shown,
                              lead=record.get("buy") or record.get("lead", ""),
                              typed=typed_inputs(args))


def _setup_choose(p):
    add_request(p, axes=False)
    p.hide("--bound", "--yield-fraction", "--yield-model", "--combination", "--method")
    add_purchase(p)
    add_catalogue(p, "choose only among the parts of --catalogue files")
    p.add_argument("--layouts", metavar="NAMES",
                   help="built-in layouts to try (default six,nine,tetrahedron); an --array "
                        "file of yours is tried beside them")
    p.add_argument("--out", metavar="FILE.xlsx",
                   help="also write the chosen design's own sheet as a workbook: every line "
                        "with what the design gives and pass/fail (new, empty, or a "
                        "workbook this tool wrote: nothing else is replaced)")
    add_report(p)


COMMANDS = (
    Command("choose", "the designs a buyer can order (part, layout, lever arm, calibration "
                      "route) certified to meet Δω*, ranked, with their Pareto front",
            _setup_choose, _choose,
            "choose --omega-min '2 rev/s' --rate-error '10 deg/s' --housing '100 mm cube'"),
)
