"""Proof by simulation: each bound grade's allocation tested on imperfect units in motion.

The draws are those of :mod:`gfimu_design.simulation.imperfect_units`.

:func:`verify` allocates a design point in each bound grade, simulates each allocation, and
gives the verdict with its margin: for a worst-case budget no sample may exceed Δω*; for an
RSS budget the violation rate is set against the promised two-sided k-σ rate.
"""

from __future__ import annotations

import functools
import math
from dataclasses import replace

import pandas as pd

from ..derivation.allocation import allocate_in_grade
from ..derivation.choices import ACCEPTED
from ..derivation.design_points import Designs
from ..derivation.joint_allocation import worst_case_of
from ..derivation.tolerances import TOLERANCE_KEYS, Tolerance
from ..errors import InputError
from ..physics.grades import PROVED_BOUNDS
from .defaults import DEFAULT_ADVERSARIAL, DEFAULT_SEED, DEFAULT_STATES, DEFAULT_UNITS
from .imperfect_units import Allocated, check_sampling, chunks, run_chunk
from .statistics import PERCENTILE, RateErrorStats, promised_fraction, verdict

VERIFY_COLUMNS = ("bound", "status", "draws", "samples", "components", "rate_error_rad_s",
                  "omega_min_rad_s", "max_rate_error_rad_s", "p999_rate_error_rad_s",
                  "fraction_above", "promised_fraction", "margin", "worst_to_prediction",
                  "verdict", "lever_arm_m", "total_error_m_s2", "accel_error_budget_m_s2",
                  *TOLERANCE_KEYS.values())



WITNESS_NODES = 10_000
"""The search behind each sheet's witness is held to this many boxes: verify uses its worst
state (legal, its rate error attained), which the search finds early; the boxes after that
only close the certified upper bound, which verify does not report."""


def _chunk_statistics(job) -> tuple[str, RateErrorStats]:
    """A task of :func:`verify`: one chunk simulated and reduced to its statistics."""
    task, total_error, keep = job
    errors, omega = run_chunk(task)
    return task.draws, RateErrorStats.of(errors, omega, task.allocated, total_error, keep)


def verify_point(designs: Designs, tolerances: dict[str, Tolerance] | None = None,
           bounds=("paper", "tight", "search"), units: int = DEFAULT_UNITS,
           states: int = DEFAULT_STATES, adversarial: int = DEFAULT_ADVERSARIAL,
           seed: int = DEFAULT_SEED, executor=None) -> pd.DataFrame:
    """Allocate one design point in each bound grade and prove each allocation by simulation.

    One row per grade and kind of draw (``random``, ``adversarial``, ``all``; for every
    worst-case sheet also ``witness``: the worst state the joint worst case's certified
    search finds for that sheet — every state of the envelope, every rate magnitude —
    replayed exactly as a legal unit, which ``all`` includes; a root-sum-square sheet is
    statistical and has none); columns VERIFY_COLUMNS. An infeasible grade is a row
    with its status. Chunks of samples run on ``executor`` (default: this process) and
    are reduced to statistics as they come, so memory stays bounded; the result does not
    depend on the executor.
    """
    if designs.count != 1:
        raise InputError("designs", "a single design point to verify", f"{designs.count}")
    check_sampling(units, states, adversarial, seed)
    if any(bound not in PROVED_BOUNDS for bound in bounds):
        raise InputError("bounds", f"grades among {', '.join(PROVED_BOUNDS)} (the yield grade "
                                   "is certified by units of its own production model)",
                         ",".join(bounds))
    rows = []
    for bound in bounds:
        graded = replace(designs, bound=bound)
        table, (witness,) = allocate_in_grade(graded, tolerances)
        row = table.iloc[0]
        base = {"bound": bound, "status": row.status,
                "rate_error_rad_s": float(designs.rate_error[0]),
                "omega_min_rad_s": float(designs.omega_min[0]),
                "promised_fraction": promised_fraction(designs),
                "lever_arm_m": row.lever_arm_m, "total_error_m_s2": row.total_error_m_s2,
                "accel_error_budget_m_s2": row.accel_error_budget_m_s2,
                **{key: row[key] for key in TOLERANCE_KEYS.values()}}
        if row.status not in ACCEPTED:
            rows.append({**base, "draws": "none", "samples": 0, "verdict": row.reason})
            continue
        allocated = Allocated.from_row(graded, row)
        tasks = chunks(allocated, units, states, adversarial, seed)
        keep = int(math.ceil((1 - PERCENTILE / 100) * 3 * (units * states + adversarial))) + 2
        found: dict[str, RateErrorStats] = {}
        jobs = [(task, float(row.total_error_m_s2), keep) for task in tasks]
        for draws, stats in (executor.map if executor else map)(_chunk_statistics, jobs):
            found[draws] = found[draws].merge(stats, keep) if draws in found else stats
        found["all"] = functools.reduce(lambda a, b: a.merge(b, keep), list(found.values()))
        rate_error = float(designs.rate_error[0])
        summaries = {draws: stats.summary(rate_error) for draws, stats in found.items()}
        if witness is None and designs.combination == "worst":
            _, witness = worst_case_of(graded, [row[key] for key in TOLERANCE_KEYS.values()],
                                       WITNESS_NODES)
        if witness is not None:
            summaries = _with_witness(summaries, witness["rate_error_rad_s"], rate_error)
        for draws, summary in summaries.items():
            rows.append({**base, "draws": draws, **summary,
                         "verdict": verdict(summary, designs)})
    return pd.DataFrame(rows, columns=list(VERIFY_COLUMNS))


def _with_witness(summaries: dict, witnessed: float, rate_error: float) -> dict:
    """The summaries with a ``witness`` row (one sample: the replayed worst state) and its
    rate error taken into ``all``."""
    above = float(witnessed > rate_error)
    row = {"samples": 1, "components": 1, "max_rate_error_rad_s": witnessed,
           "p999_rate_error_rad_s": witnessed, "fraction_above": above,
           "margin": rate_error / witnessed if witnessed > 0 else math.inf,
           "worst_to_prediction": math.nan}
    everything = dict(summaries["all"])
    if witnessed > everything.get("max_rate_error_rad_s", 0.0):
        everything["max_rate_error_rad_s"] = witnessed
        everything["margin"] = row["margin"]
    if above and not everything.get("fraction_above"):
        everything["fraction_above"] = 1.0 / max(everything.get("components", 1), 1)
    everything["samples"] = everything.get("samples", 0) + 1
    return {**{k: v for k, v in summaries.items() if k != "all"}, "witness": row,
            "all": everything}
