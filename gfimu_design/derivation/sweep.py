"""Sweeps: allocations over a grid of design points, and the size–cost Pareto front.

A sweep varies the lever arm and any of ω*, Δω*, ω max (or |W0|, |ω̇|) over axes and
allocates the budget at every point of their grid (lever arm fastest), through the vectorised
closed form where it applies. :func:`pareto_front` marks the points no other point beats on
both size (lever arm) and cost, among points of the same ω*, Δω* and envelope. In the
grades with no closed form of the smallest feasible lever arm (``search``, ``joint``), a
sweep reports the grid's (:func:`grid_lever_arm_min`).

A big grid runs in chunks of whole lever-arm series (so each chunk holds whole Pareto groups),
as tasks of an executor (gfimu_design.execution); :func:`sweep_tables` yields them as they
come, so that a writer (gfimu_design.io.table_files) keeps memory bounded whatever the size
of the grid. In the grades without a closed form a point costs a search (0.1 s to tens of
seconds), so each point is a task of its own, spread over every worker, and the chunks are
joined from them here (:func:`_joined`).
"""

from __future__ import annotations

import os

import numpy as np
import pandas as pd

from ..errors import InputError
from ..physics.grades import GRADES
from .allocation import allocate
from .choices import ACCEPTED
from .design_points import Designs
from .tolerances import Tolerance

GROUP_COLUMNS = ("omega_min_rad_s", "rate_error_rad_s", "specific_force_m_s2",
                 "omega_max_rad_s", "angular_accel_rad_s2")
DEFAULT_CHUNK = 1 << 13
"""Points per task (rounded to whole lever-arm series): small enough that two workers and
their chunks in flight stay within 250 MiB (a 10^6-point sweep to CSV peaked at 553 MiB with
chunks of 2^16 points, 229 MiB with 2^13, taking 6 % longer; benchmarks/run.py)."""
ROW_BYTES = 4096  # a table row in memory, with its copies on the way to the screen or a file


def check_in_memory(count: int) -> None:
    """InputError unless a table of ``count`` rows fits in half the memory available now."""
    needed, available = count * ROW_BYTES, available_memory()
    if needed > available / 2:
        raise InputError("points", f"a grid whose table fits in memory (about {needed / 1e9:.3g}"
                                   f" GB for {count:,} points, {available / 1e9:.3g} GB "
                                   "available): stream it to a file (sweep --out FILE)", count,
                         "the sweep's grid")


def available_memory() -> int:
    """Bytes of memory available now (MemAvailable of /proc/meminfo; elsewhere the total)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def pareto_front(table: pd.DataFrame, size: str = "lever_arm_m", cost: str = "cost") -> np.ndarray:
    """True for rows on the Pareto front of ``size`` against ``cost`` (both minimised),
    within each group of GROUP_COLUMNS; failed points (NaN cost), and points of no group
    (a NaN in GROUP_COLUMNS), are never on it.

    All groups at once: the rows sorted by group, size, cost; a row is on the front where it
    is its group's first or costs less than every row before it in the group."""
    values = table[cost].to_numpy(dtype=float)
    order, first = _grouped(table, np.isfinite(values), table[size].to_numpy(dtype=float),
                            values)
    values = values[order]
    best = pd.Series(values).groupby(np.cumsum(first)).cummin().to_numpy()
    front = np.zeros(len(table), dtype=bool)
    front[order] = first | (values < np.concatenate([[np.inf], best])[:-1])
    return front


def _grouped(table: pd.DataFrame, keep: np.ndarray, *within: np.ndarray):
    """The rows where ``keep`` whose group (GROUP_COLUMNS) is known, sorted by group and in
    it by the arrays ``within`` (the first the most significant), and, per sorted row,
    whether it is its group's first."""
    keys = np.stack([table[name].to_numpy(dtype=float) for name in GROUP_COLUMNS])
    rows = np.flatnonzero(keep & ~np.isnan(keys).any(axis=0))
    order = rows[np.lexsort(tuple(values[rows] for values in reversed(within))
                            + tuple(keys[:, rows]))]
    keys = keys[:, order]
    first = np.ones(order.size, dtype=bool)
    first[1:] = (keys[:, 1:] != keys[:, :-1]).any(axis=0)
    return order, first


def grid_lever_arm_min(table: pd.DataFrame) -> np.ndarray:
    """Per row, the smallest lever arm of its lever-arm series (the rows of its group of
    GROUP_COLUMNS) from which every larger one of the series is feasible: the grid's answer
    for the grades with no closed form of it (``search``, ``joint``), to within the grid's
    step. NaN where the series' smallest lever arm is already feasible (the limit lies below
    the grid), where its largest is not, and for rows of no group."""
    sizes = table["lever_arm_m"].to_numpy(dtype=float)
    solved = table["status"].isin(ACCEPTED).to_numpy()
    order, first = _grouped(table, np.ones(len(table), dtype=bool), -sizes)  # largest first
    group = np.cumsum(first)
    from_here = pd.Series(solved[order]).groupby(group).cummin().to_numpy()
    smallest = pd.Series(sizes[order]).groupby(group).transform("min").to_numpy()
    limit = pd.Series(np.where(from_here, sizes[order], np.inf)).groupby(group).transform(
        "min").to_numpy()
    result = np.full(len(table), np.nan)
    result[order] = np.where(np.isfinite(limit) & (limit > smallest), limit, np.nan)
    return result


def _finished(table: pd.DataFrame) -> pd.DataFrame:
    """A sweep's table with its Pareto front, and in the grades without a closed form of the
    smallest feasible lever arm, the grid's (:func:`grid_lever_arm_min`)."""
    table["pareto"] = pareto_front(table)
    if len(table) and not GRADES[table["bound"].iloc[0]].closed_form:
        table["lever_arm_min_feasible_m"] = grid_lever_arm_min(table)
    return table


def _chunk(job):
    """A task: the finished allocation table of one slice of a grid (passed through
    ``finish`` where given, in the worker)."""
    grid, start, stop, tolerances, method, finish = job
    table = _finished(allocate(grid.designs(start, stop), tolerances, method))
    return table if finish is None else finish(table)


POINT_GROUP = 8
"""Points per task in a grade without a closed form: a point's search takes from 0.1 s to
seconds, and each point of a group after the first starts its search from the one before
(the joint grade's warm start: half the boxes, benchmarks/run.py), while a 100-point sweep
still makes 13 tasks to spread over the workers."""
GROUP_WINDOW = 16
"""Groups in flight: results come in grid order, so that no worker waits behind a slow
group (one task per worker would let it); a group's result is a few small rows."""


def _points(job):
    """A task of a grade without a closed form: the allocation table of one slice of a grid
    (a group of POINT_GROUP points)."""
    grid, start, stop, tolerances, method = job
    return allocate(grid.designs(start, stop), tolerances, method)


def _joined(points, tolerances, method, executor, size: int, finish):
    """The chunks of ``size`` points of a grid in a grade without a closed form: one task per
    group of up to POINT_GROUP points of a chunk (on ``executor``), joined here into the
    chunks (whole lever-arm series), each finished (Pareto front, the grid's smallest lever
    arm; then ``finish``) here."""
    chunks = [range(start, min(start + size, points.count))
              for start in range(0, points.count, size)]
    groups = [[(points, first, min(first + POINT_GROUP, chunk.stop), tolerances, method)
               for first in chunk[::POINT_GROUP]] for chunk in chunks]
    jobs = [job for chunk in groups for job in chunk]
    tables = (executor.map(_points, jobs, window=GROUP_WINDOW) if executor else
              map(_points, jobs))
    for chunk in groups:
        table = _finished(pd.concat([next(tables) for _ in chunk], ignore_index=True))
        yield table if finish is None else finish(table)


def sweep_tables(points, tolerances: dict[str, Tolerance] | None = None,
                 method: str = "auto", executor=None, chunk: int = DEFAULT_CHUNK,
                 finish=None):
    """The allocation tables, with their ``pareto`` column, of a grid's chunks, in grid order
    and as they come, so that a caller can stream them to a file.

    ``points`` is a :class:`~gfimu_design.derivation.design_points.Designs` (one table) or a
    :class:`~gfimu_design.derivation.design_points.DesignGrid` (chunks of whole lever-arm
    series run on ``executor``, default this process). ``finish``, a picklable function of a
    table, runs in the worker on each (a writer's encoding, say) and its results are yielded.
    """
    if isinstance(points, Designs):
        table = _finished(allocate(points, tolerances, method))
        return iter([table if finish is None else finish(table)])
    size = max(points.block, chunk // points.block * points.block)
    if not GRADES[points.settings["bound"]].closed_form:
        return _joined(points, tolerances, method, executor, size, finish)
    jobs = [(points, start, start + size, tolerances, method, finish)
            for start in range(0, points.count, size)]
    return (executor.map if executor else map)(_chunk, jobs)


def sweep_grid(points, tolerances: dict[str, Tolerance] | None = None, method: str = "auto",
          executor=None, chunk: int = DEFAULT_CHUNK) -> pd.DataFrame:
    """The allocation table of every design point, with a ``pareto`` column (the tables of
    :func:`sweep_tables` joined); InputError before any work where it would not fit in
    memory (stream :func:`sweep_tables` to a file instead)."""
    check_in_memory(points.count)
    return pd.concat(list(sweep_tables(points, tolerances, method, executor, chunk)),
                     ignore_index=True)
