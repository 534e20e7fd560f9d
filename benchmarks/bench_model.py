"""Benchmark of the paper's model: relations (3)–(7), (10) and reading model + estimator.

Run: ``.venv/bin/python benchmarks/bench_model.py`` (writes the table to docs/performance.md).
Each vectorised figure is measured beside a plain per-point Python loop in the same run, on
a subset, and the ratio is per point: these machines are shared and noisy, ratios travel.
"""

from __future__ import annotations

import platform
import time
from pathlib import Path

import numpy as np

from gfimu_design import accuracy
from gfimu_design.array import six_axis
from gfimu_design.envelope import MotionEnvelope
from gfimu_design.estimator import estimate_six
from gfimu_design.installation import installation_coefficients
from gfimu_design.readings import Motion, readings

POINTS = 10**6
LOOP_POINTS = 10**4
REPEATS = 5


def best_of(func, repeats=REPEATS) -> float:
    """Smallest wall time of ``repeats`` calls (s)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def relations(accel, v, w, dw, force, wmax, wdot):
    """Every relation of (5)–(7) and (10) over arrays of design points."""
    accuracy.omega_minmin(accel, v)
    accuracy.optimal_rate_error(accel, v)
    accuracy.region_lower_boundary(dw, accel, v)
    accuracy.accel_error_budget(w, dw, v)
    installation_coefficients(MotionEnvelope(force, wmax, wdot), v)


def relations_loop(*columns):
    for point in zip(*columns):
        relations(*(float(x) for x in point))


def model(lever_arm, motion):
    return estimate_six(readings(six_axis(lever_arm), motion), lever_arm).omega_abs


def model_loop(lever_arm, motion):
    for k in range(motion.omega.shape[0]):
        model(lever_arm, Motion(motion.specific_force[k], motion.omega[k],
                                motion.angular_accel[k]))


def machine() -> str:
    cpu = next((line.split(":", 1)[1].strip() for line in
                Path("/proc/cpuinfo").read_text().splitlines() if "model name" in line),
               platform.processor() or "unknown CPU")
    import os
    return (f"{cpu}, {os.cpu_count()} cores; Python {platform.python_version()}, "
            f"numpy {np.__version__}; {platform.system()} {platform.release()}")


def run() -> list[tuple[str, float, float, float]]:
    rng = np.random.default_rng(0)
    columns = (rng.uniform(1e-5, 1e-2, POINTS), rng.uniform(0.01, 0.5, POINTS),
               rng.uniform(1, 100, POINTS), rng.uniform(1e-3, 1e-1, POINTS),
               rng.uniform(0, 50, POINTS), rng.uniform(1, 100, POINTS),
               rng.uniform(0, 100, POINTS))
    subset = tuple(c[:LOOP_POINTS] for c in columns)
    motion = MotionEnvelope(30.0, 50.0, 100.0).sample(rng, POINTS)
    small = Motion(motion.specific_force[:LOOP_POINTS], motion.omega[:LOOP_POINTS],
                   motion.angular_accel[:LOOP_POINTS])
    rows = []
    for name, fast, slow in (
        ("relations (5)–(7), (10)", lambda: relations(*columns), lambda: relations_loop(*subset)),
        ("reading model (1) + estimator (2)", lambda: model(0.05, motion),
         lambda: model_loop(0.05, small)),
    ):
        vector = best_of(fast)
        loop = best_of(slow, repeats=1) * POINTS / LOOP_POINTS
        rows.append((name, vector, loop, loop / vector))
    return rows


def write(rows, path=Path(__file__).resolve().parents[1] / "docs" / "performance.md"):
    lines = [
        "# Performance",
        "",
        f"Machine: {machine()}. Written by `benchmarks/bench_model.py` "
        f"on {time.strftime('%Y-%m-%d')}.",
        "",
        f"Times for {POINTS:,} points (best of {REPEATS}); the loop is a plain per-point Python "
        f"loop over the same API on {LOOP_POINTS:,} points, scaled to {POINTS:,}.",
        "",
        "| what | vectorised, s | per-point loop, s (scaled) | ratio |",
        "|---|---:|---:|---:|",
    ]
    lines += [f"| {name} | {vec:.4f} | {loop:.1f} | {ratio:,.0f}× |"
              for name, vec, loop, ratio in rows]
    path.parent.mkdir(exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    write(run())
