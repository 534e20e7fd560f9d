"""One design point's requirement, whole: the allocation in its grade, the joint grade's
sheet beside a worst-case grade, the complete sheet (:mod:`.purchase`) and, where
infeasible, the ways out (:mod:`.remedies`) — what ``gfimu-design requirements`` prints and
``gfimu_design.requirements`` returns."""

from __future__ import annotations

import numpy as np

from ..derivation.allocation import allocate_in_grade
from ..derivation.choices import ACCEPTED
from ..derivation.design_points import Designs
from ..derivation.joint_allocation import beside_joint
from ..derivation.tolerances import Tolerance, resolve
from ..derivation.yield_allocation import decoded
from ..physics.grades import GRADES
from .calibration import Routes
from .parts import Part, check
from .purchase import PurchaseTerms, purchase_record, sheet_lines
from .remedies import remedies, smallest_lever_arm, smallest_rate_error
from .remedy_limits import Limits, held_to


def derive(designs: Designs, tolerances: dict[str, Tolerance] | None, terms: PurchaseTerms,
           method: str = "auto", joint_sheet: bool = True, smallest_feasible: bool = False,
           routes: Routes | None = None, limits: Limits | None = None):
    """The requirement of the one point ``designs``: its allocation row (a dict, with the
    complete sheet's keys, ``sheet`` where solved and ``remedies`` where infeasible) and the
    joint grade's witness (None in other grades); ``smallest_feasible``: search the smallest
    feasible lever arm and Δω* of a feasible point in a grade without their closed form;
    ``routes``: the calibration route the sheet's ε and η call for; ``limits``: what the
    ways out are held to (:func:`complete`)."""
    tolerances = resolve(tolerances)
    table, (witness,) = allocate_in_grade(designs, tolerances, method)
    if joint_sheet and not GRADES[designs.bound].certified and designs.combination == "worst":
        table = beside_joint(table, designs, tolerances)
    return complete(table.iloc[0], designs, tolerances, terms,
                    smallest_feasible=smallest_feasible, routes=routes, limits=limits), witness


def complete(row, designs: Designs, tolerances: dict[str, Tolerance], terms: PurchaseTerms,
             with_remedies: bool = True, smallest_feasible: bool = False,
             routes: Routes | None = None, limits: Limits | None = None) -> dict:
    """Allocation ``row`` as a dict with the complete sheet and, where infeasible (and
    ``with_remedies``), the remedies, the smallest feasible lever arm among them. A feasible
    point's smallest lever arm in a grade without its closed form (``search``, ``joint``)
    costs a search per grid point, several times the sheet's, and its smallest Δω* in the
    certified grade a search to 1 %: they are searched only where ``smallest_feasible`` asks
    (else left NaN, and the sheet does not wait for them). Given ``routes``, the
    calibration route its ε and η call for (:meth:`~.calibration.Routes.route_for`); given
    ``limits``, each way out says which of them it breaks (:mod:`.remedy_limits`)."""
    record = decoded({"grade": GRADES[designs.bound].label, **dict(row.items())})
    record.update(purchase_record(row, designs, terms))
    if row["status"] in ACCEPTED:
        record["sheet"] = sheet_lines(row, designs, terms, record)
        if routes is not None:
            record.update(routes.route_for(float(row["misalignment_tol_rad"]),
                                           float(row["position_tol_m"])))
    if row["status"] == "infeasible" and with_remedies:
        record["remedies"] = remedies(row, designs, tolerances)
        if limits is not None:
            record["remedies"] = held_to(record["remedies"], designs, tolerances, terms,
                                         limits)
    asked = smallest_feasible and row["status"] in ACCEPTED
    if with_remedies and asked and GRADES[designs.bound].certified:
        record["rate_error_min_feasible_rad_s"] = smallest_rate_error(designs, tolerances)
    wanted = row["status"] == "infeasible" or asked
    if with_remedies and wanted and not np.isfinite(record.get("lever_arm_min_feasible_m",
                                                               np.nan)):
        record["lever_arm_min_feasible_m"], record["lever_arm_min_feasible_rtol"] = \
            _smallest_lever_arm(record, designs, tolerances)
        if row["status"] == "infeasible" and record.get("joint_status") == "optimal":
            record["remedies"].append({"remedy": "bound", "key": "bound", "value_si": None,
                                       "text": "the joint grade (the default, certified) is "
                                               "feasible here"})
    return record


def _smallest_lever_arm(record: dict, designs: Designs, tolerances) -> tuple:
    """The smallest feasible lever arm in a grade without its closed form (``search``,
    ``joint``), and how far beyond the limit it may be: the lever-arm remedy where the point
    is infeasible, else searched below the given lever arm (:mod:`.remedies`)."""
    for way in record.get("remedies", ()):
        if way["remedy"] == "lever_arm":
            return way["value_si"], way["rtol"]
    return smallest_lever_arm(designs, tolerances, record["status"] in ACCEPTED)


def buildable(record: dict, designs: Designs, terms: PurchaseTerms, parts: list[Part]) -> dict:
    """Whether a solved sheet (``record``, with its calibration route) can be bought and
    built as it stands: some catalogue part meets every line as bought, and some calibration
    route reaches its ε and η. ``buildable`` and ``buildable_reason`` (which of the two fails,
    and where to go: ``parts`` re-solves the sheet around each part, ``choose`` finds the
    designs real parts make); {} for a sheet not solved."""
    if record["status"] not in ACCEPTED:
        return {}
    met = [part.name for part in parts if check(part, record, designs, terms)["meets"]]
    reasons = []
    if not met:
        reasons.append("no catalogue part meets every line of it as bought (a figure its "
                       "datasheet does not give never passes)")
    if record.get("calibration_route") is None and "calibration_reason" in record:
        reasons.append(f"no calibration route reaches its ε and η "
                       f"({record['calibration_reason']})")
    if not reasons:
        return {"buildable": True, "buildable_reason": f"{', '.join(met)} meets it as bought, "
                                                       f"{record['calibration_route']} "
                                                       "reaches its ε and η"}
    return {"buildable": False, "buildable_reason": "; ".join(reasons) + (
        "; the sheet is the technology limits' split, not a real part's: parts re-solves it "
        "around each part, choose finds the designs real parts make")}
