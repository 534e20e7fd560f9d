"""Studies computed: the table (a DataFrame) of each kind a study file names
(:mod:`gfimu_design.io.study_files`: the format, read and checked), one runner per kind in
RUNNERS, and a whole study's tables in order.

:func:`run_table` computes one table, :func:`run_study` every table of a study; the same
functions serve a notebook (with :func:`gfimu_design.io.study_files.load_study`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..buying.design_choice import choose
from ..buying.parts import flat_row
from ..buying.requirement import derive
from ..derivation.joint_allocation import beside_joint
from ..derivation.layout_comparison import compare
from ..derivation.lever_arm_allocation import allocate_lever_arm
from ..derivation.sweep import pareto_front, sweep_grid
from ..derivation.yield_allocation import encoded
from ..errors import InputError
from ..execution.executors import executor as make_executor
from ..io.calibration_routes import load_routes
from ..io.columns import COLUMNS
from ..io.part_verdicts import flat_designs, judge_parts
from ..io.study_files import Study, TableSpec
from ..io.toml_files import find_line
from ..io.units import datasheet
from ..physics.accuracy import (
    accel_error_budget,
    omega_minmin,
    optimal_rate_error,
    region_lower_boundary,
)
from ..physics.envelope import MotionEnvelope
from ..physics.installation import installation_coefficients
from ..simulation.verification import verify_point


def _omega_minmin(p: dict, executor) -> pd.DataFrame:
    """Table 1, Fig. 4: Ω_minmin (6) and the optimal Δω** for each ΔA^max."""
    accel = p["accel_error"]
    return pd.DataFrame({
        "convention": p["convention"], "relative_error": p["relative_error"],
        "lever_arm_m": p["lever_arm"], "accel_error_m_s2": accel,
        "omega_minmin_rad_s": omega_minmin(accel, p["lever_arm"], p["relative_error"],
                                           p["convention"]),
        "rate_error_opt_rad_s": optimal_rate_error(accel, p["lever_arm"],
                                                   p["relative_error"], p["convention"])})


def _region(p: dict, executor) -> pd.DataFrame:
    """Fig. 3: the lower boundary Ω' (5) of the effective region over (ΔA^max, Δω*)."""
    accel, rate = (g.ravel() for g in np.meshgrid(p["accel_error"], p["rate_error"],
                                                 indexing="ij"))
    return pd.DataFrame({
        "convention": p["convention"], "relative_error": p["relative_error"],
        "lever_arm_m": p["lever_arm"], "accel_error_m_s2": accel, "rate_error_rad_s": rate,
        "omega_lower_rad_s": region_lower_boundary(rate, accel, p["lever_arm"],
                                                   p["relative_error"], p["convention"])})


def _budget(p: dict, executor) -> pd.DataFrame:
    """Fig. 5: the accelerometer budget (7) over (ω*, Δω*)."""
    omega, rate = (g.ravel() for g in np.meshgrid(p["omega_min"], p["rate_error"],
                                                 indexing="ij"))
    return pd.DataFrame({
        "convention": p["convention"], "lever_arm_m": p["lever_arm"],
        "omega_min_rad_s": omega, "rate_error_rad_s": rate,
        "accel_error_budget_m_s2": accel_error_budget(omega, rate, p["lever_arm"],
                                                      p["convention"])})


def _installation(p: dict, executor) -> pd.DataFrame:
    """The worked example of (10): the coefficients of ε and η in each grade."""
    envelope = MotionEnvelope(p["specific_force"], p["omega_max"], p["angular_accel"])
    rows = []
    for bound in p["bounds"]:
        coeffs = installation_coefficients(envelope, p["lever_arm"], bound)
        rows.append({"bound": bound, "specific_force_m_s2": envelope.specific_force,
                     "omega_max_rad_s": envelope.omega_max,
                     "angular_accel_rad_s2": envelope.angular_accel,
                     "lever_arm_m": p["lever_arm"],
                     "misalignment_coeff_m_s2_per_rad": coeffs.misalignment_coeff_m_s2_per_rad,
                     "position_coeff_per_s2": coeffs.position_coeff_per_s2})
    return pd.DataFrame(rows)


def _allocation(p: dict, executor) -> pd.DataFrame:
    """Requirements, sweeps and trade-offs: one point's whole requirement (the record of
    ``requirements``), a grid's allocation (with the joint sheet beside it if asked), or the
    lever arm as a design variable."""
    if p["lever_arm_range"] is not None:
        frame = allocate_lever_arm(p["grid"].designs(), p["lever_arm_range"], p["tolerances"])
        frame["pareto"] = pareto_front(frame)
        return frame
    if p["grid"].count == 1:
        return requirement_row(p)
    frame = sweep_grid(p["grid"], p["tolerances"], p["method"], executor)
    if p["joint_beside"]:
        frame = beside_joint(frame, p["grid"].designs(), p["tolerances"])
    return frame


def _verification(p: dict, executor) -> pd.DataFrame:
    """Proof by simulation of one design point in each grade of ``bounds``."""
    return verify_point(p["grid"].designs(), p["tolerances"], p["bounds"], p["units"],
                        p["states"], p["adversarial"], p["seed"], executor)


def _parts(p: dict, executor) -> pd.DataFrame:
    """The catalogue's parts checked against one point's sheet, each re-allocated."""
    _, checked = judge_parts(p["grid"].designs(), p["tolerances"], p["terms"], p["parts"],
                             p.get("routes"))
    return pd.DataFrame([flat_row(c) for c in checked])


def _choose(p: dict, executor) -> pd.DataFrame:
    """The designs a buyer can order, certified, ranked, with their Pareto front."""
    grid = p["grid"]
    arrays = p.get("arrays")
    if arrays is None:  # a study's design array is tried beside the built-in layouts
        arrays = {grid.layout_name: grid.designs().layout} if "layout" in grid.settings else {}
    table, _ = choose(grid.designs(), p["tolerances"], p["terms"], p["parts"],
                      p.get("routes") or load_routes(), p["housing"], p["layouts"], arrays)
    return flat_designs(table)


def _layouts(p: dict, executor) -> pd.DataFrame:
    """Built-in layouts compared like for like."""
    return compare(p["layouts"],
                   MotionEnvelope(p["specific_force"], p["omega_max"], p["angular_accel"]),
                   p["accel_error"], p["omega_min"], p["rate_error"], p["relative_error"],
                   p["lever_arm"], p["housing"])


def _layout_optimisation(p: dict, executor) -> pd.DataFrame:
    """An optimised layout beside the built-in ones of its count."""
    from ..derivation.layout_optimisation import optimise_layout

    return optimise_layout(p["problem"], p["starts"], p["seed"], p["evaluations"])[0]


RUNNERS = {"omega_minmin": _omega_minmin, "region": _region, "budget": _budget,
           "installation": _installation, "allocation": _allocation,
           "verification": _verification, "parts": _parts, "choose": _choose,
           "layouts": _layouts, "layout_optimisation": _layout_optimisation}
"""The runner of each table kind (io.study_files.KINDS): ``run(params, executor)``."""


def run_table(table: TableSpec, executor=None) -> pd.DataFrame:
    """The DataFrame of one table (columns named in gfimu_design.io.columns); sweeps and
    verifications run their chunks on ``executor`` (default: this process)."""
    return RUNNERS[table.kind](table.params, executor)


def requirement_row(params: dict) -> pd.DataFrame:
    """A one-point allocation table: the requirement record that ``gfimu-design
    requirements`` prints (:func:`gfimu_design.buying.requirement.derive`: the
    allocation, the joint sheet beside it where ``joint_beside``, the complete sheet, the
    smallest feasible lever arm, the ways out), as one row; its sheet lines are the report's
    requirement sheet, its ways out one line of text."""
    record, _ = derive(params["grid"].designs(), params["tolerances"], params["terms"],
                       params["method"], joint_sheet=params["joint_beside"])
    return record_row(record)


def record_row(record: dict) -> pd.DataFrame:
    """A requirement record (:func:`gfimu_design.buying.requirement.derive`) as the one
    row of a study's allocation table: its sheet lines left to the report's requirement
    sheet, its ways out one line of text, its structures as JSON text."""
    record = {key: value for key, value in record.items() if key != "sheet"}
    if "remedies" in record:
        record["remedies"] = remedies_text(record["remedies"])
    return pd.DataFrame([encoded(record)])


def remedies_text(ways: list[dict]) -> str:
    """The ways out of an infeasible point as one line of a table (those that exist), e.g.
    ``lever arm v 18.25 mm: a lever arm of this works …; …``."""
    found = []
    for way in ways:
        if way["value_si"] is None and way["remedy"] != "bound":
            continue
        label, kind = COLUMNS[way["key"]]
        value = "" if way["value_si"] is None else (
            datasheet(way["value_si"], kind) or f"{way['value_si']:.4g}")
        found.append(f"{label} {value}: {way['text']}".replace(" :", ":"))
    return "; ".join(found) or "none found"


def run_study(study: Study, progress=None, executor=None) -> dict[str, pd.DataFrame]:
    """Every table of ``study``, by name, in order; ``progress(name)`` is told each one done.

    Chunks run on ``executor``, or else on :func:`study_executor` of the study.
    """
    runner = executor or study_executor(study)
    tables = {}
    try:
        for table in study.tables:
            tables[table.name] = run_table(table, runner)
            if progress is not None:
                progress(table.name)
    finally:
        if executor is None:
            runner.close()
    return tables


def study_executor(study: Study, name: str | None = None, scheduler: str | None = None,
                   workers: int | None = None):
    """The executor of a run of ``study``: ``name`` and ``workers`` if given, else the
    study's. A scheduler address in the study file is used only when ``scheduler`` repeats
    it: a file must not make the tool connect to an address the user did not choose (Dask
    unpickles what a scheduler sends)."""
    name = name or study.executor
    if name == "dask" and scheduler is None and study.scheduler is not None:
        line = find_line(study.source, ["[study]"], "scheduler") if study.source else None
        raise InputError("scheduler", "an address confirmed on the command line before it is "
                                      f"used (--scheduler {study.scheduler})", study.scheduler,
                         f"{study.source}:{line}: study.scheduler" if line else
                         f"{study.source}: study.scheduler")
    return make_executor(name, scheduler, study.workers if workers is None else workers)


