"""The benchmark suite: every speed target, measured side by side in one run.

Run: ``.venv/bin/python benchmarks/run.py`` — writes the table to docs/performance.md
(about eight minutes here: the scaling runs go up to a 10^7-point sweep).
These machines are shared and noisy: each figure is the best of a few runs, and each
comparison is made in the same run, so the ratios travel better than the times.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gfimu_design.derivation import allocation_table, closed_form
from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.design_points import Designs
from gfimu_design.derivation.sweep import sweep_grid
from gfimu_design.derivation.tolerances import resolve
from gfimu_design.io import design_input
from gfimu_design.physics import accuracy
from gfimu_design.physics.array import six_axis
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.estimator import estimate_six
from gfimu_design.physics.installation import installation_coefficients
from gfimu_design.physics.readings import Motion, readings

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


# -- what the hardware allows ---------------------------------------------------------------

def memory_bandwidth() -> float:
    """Bytes per second a core moves through memory: a 256 MiB copy (read and write)."""
    source = np.ones(1 << 25)
    target = np.empty_like(source)
    return 2 * source.nbytes / best_of(lambda: np.copyto(target, source))


def file_bandwidth(folder) -> float:
    """Bytes per second written into a new file here (the page cache; 256 MiB, 8 MiB at a
    time), what a table file is written through."""
    block, count = bytes(8 << 20), 32

    def write():
        path = Path(folder) / "bandwidth.bin"
        with path.open("wb", buffering=0) as handle:
            for _ in range(count):
                handle.write(block)
        path.unlink()
    return len(block) * count / best_of(write, 3)


def nbytes(*values) -> int:
    """Bytes held by arrays, nested in tuples, lists, dicts or dataclasses."""
    total = 0
    for value in values:
        if isinstance(value, np.ndarray):
            total += value.nbytes
        elif isinstance(value, (tuple, list)):
            total += nbytes(*value)
        elif isinstance(value, dict):
            total += nbytes(*value.values())
        elif hasattr(value, "__dict__"):
            total += nbytes(*vars(value).values())
    return total


def traffic(size: int, bandwidth: float) -> tuple[str, float]:
    """The floor of a pass that reads its inputs and writes its outputs once (``size``
    bytes) at ``bandwidth``."""
    return f"{size / 1e6:,.0f} MB through memory at {bandwidth / 1e9:.1f} GB/s", size / bandwidth


# -- the paper's model ----------------------------------------------------------------------

def relations(accel, v, w, dw, force, wmax, wdot):
    """Every relation of (5)–(7) and (10) over arrays of design points."""
    return (accuracy.omega_minmin(accel, v), accuracy.optimal_rate_error(accel, v),
            accuracy.region_lower_boundary(dw, accel, v), accuracy.accel_error_budget(w, dw, v),
            installation_coefficients(MotionEnvelope(force, wmax, wdot), v))


def model(lever_arm, motion):
    """Reading model (1) and estimator (2) over all motion states."""
    return estimate_six(readings(six_axis(lever_arm), motion), lever_arm).omega_abs


def bench_model(rng, bandwidth):
    columns = (rng.uniform(1e-5, 1e-2, POINTS), rng.uniform(0.01, 0.5, POINTS),
               rng.uniform(1, 100, POINTS), rng.uniform(1e-3, 1e-1, POINTS),
               rng.uniform(0, 50, POINTS), rng.uniform(1, 100, POINTS),
               rng.uniform(0, 100, POINTS))
    subset = [tuple(float(c[i]) for c in columns) for i in range(LOOP_POINTS)]
    motion = MotionEnvelope(30.0, 50.0, 100.0).sample(rng, POINTS)
    states = [Motion(motion.specific_force[k], motion.omega[k], motion.angular_accel[k])
              for k in range(LOOP_POINTS)]
    scale = POINTS / LOOP_POINTS
    rows = []
    vector = best_of(lambda: relations(*columns))
    loop = best_of(lambda: [relations(*point) for point in subset], 1) * scale
    rows.append(("relations (5)–(7), (10), 10^6 design points", vector, "per-point loop",
                 loop, "< 0.1 s", vector < 0.1,
                 traffic(nbytes(columns, relations(*columns)), bandwidth)))
    vector = best_of(lambda: model(0.05, motion))
    loop = best_of(lambda: [model(0.05, state) for state in states], 1) * scale
    rows.append(("reading model (1) + estimator (2), 10^6 motion states", vector,
                 "per-state loop", loop, "< 1 s", vector < 1.0,
                 traffic(nbytes(motion, model(0.05, motion)), bandwidth)))
    return rows


# -- the allocation -------------------------------------------------------------------------

def random_designs(rng, count):
    return Designs(rng.uniform(0.05, 0.3, count), rng.uniform(5, 20, count),
                   rng.uniform(0.005, 0.05, count), 9.81, 40.0)


def bench_allocation(rng, bandwidth):
    rows = []
    designs = random_designs(rng, 40)
    allocate(designs, method="cvxpy")  # compile the DPP problem once, as a sweep would
    dpp = best_of(lambda: allocate(designs, method="cvxpy"), 3) / designs.count
    rebuild = best_of(lambda: allocate(designs, method="cvxpy_rebuild"), 3) / designs.count
    solver = ("Clarabel's own solves of the points", _clarabel_alone(designs) / designs.count)
    rows.append(("allocation, DPP re-solve, per point", dpp, "new cvxpy problem per point",
                 rebuild, ">= 5× faster", rebuild / dpp >= 5, solver))
    direct = best_of(lambda: allocate(designs, method="clarabel"), 3) / designs.count
    rows.append(("allocation, Clarabel called directly, per point", direct,
                 "DPP re-solve through cvxpy", dpp, ">= 5× faster", dpp / direct >= 5, solver))
    many = random_designs(rng, 10**5)
    closed = best_of(lambda: allocate(many), 3)
    table = allocate(many)
    rows.append(("allocation, closed form, 10^5 points, the whole table", closed,
                 "DPP re-solves (scaled)", dpp * many.count, ">= 10^5 points/s",
                 many.count / closed >= 1e5,
                 traffic(int(table.memory_usage(deep=True).sum()), bandwidth)))
    rows.append(bench_kkt(many, bandwidth))
    grid = design_input.designs({"lever_arm": "5 mm:200 mm:100:log", "bound": "paper",
                                 "omega_min": "1 rev/s:5 rev/s:100"}, axes_allowed=True)
    swept = best_of(lambda: sweep_grid(grid), 3)
    rows.append(("sweep, 100 lever arms × 100 rates (10^4 points)", swept,
                 "DPP re-solves (scaled)", dpp * grid.count, "< 2 s", swept < 2.0, None))
    return rows


def _normalised(designs):
    """The tolerance table and the normalised coefficients g of the feasible points."""
    lower, upper, c, k, _ = allocation_table.tolerance_table(resolve(None))
    g = allocation_table.coefficients_at(designs.terms(), designs.lever_arm,
                                         designs.count) / designs.budget()[:, None]
    return g[np.sum(g * lower, axis=1) <= 1.0], c, k, lower, upper


def _clarabel_alone(designs) -> float:
    """Clarabel's solves of the points' programs alone, built beforehand (the floor of both
    solver paths)."""
    import clarabel

    from gfimu_design.derivation import conic_gp

    g, c, k, lower, upper = _normalised(designs)
    p, objective, a, first, rows = conic_gp._matrices(tuple(k), 1, (True,) * len(k))
    problems = [(p, objective, a, conic_gp._rhs(row, c, lower, upper, 1, first, rows),
                 conic_gp._cones(first, len(k)),
                 conic_gp._settings(tuple(conic_gp.POINT_SETTINGS.items()))) for row in g]
    return best_of(lambda: [clarabel.DefaultSolver(*problem).solve() for problem in problems],
                   3) * designs.count / len(g)


def bench_kkt(designs, bandwidth):
    """The closed form's solve alone (the tolerances and multiplier of every feasible point,
    on one core): the exact piecewise solution beside Newton's method, the old path."""
    g, c, k, lower, upper = _normalised(designs)
    exact = best_of(lambda: closed_form.kkt_solve(g, c, k, lower, upper, 1))
    newton = best_of(lambda: closed_form._newton(g, c, k, lower, upper, 1))
    rate = g.shape[0] / exact
    return (f"closed-form solve, {g.shape[0]:,} feasible points ({rate:,.3g} points/s)", exact,
            "Newton's method (the old path)", newton, ">= 3e6 points/s", rate >= 3e6,
            traffic(nbytes(g, closed_form.kkt_solve(g, c, k, lower, upper, 1)), bandwidth))


def bench_joint(rng, bandwidth):
    """The joint grade: one certified allocation of the default design, and a 100-point
    lever-arm sweep, beside the tight grade's closed form of the same points."""
    point = Designs(0.1, 4 * np.pi, np.radians(1.0), 9.80665, 10 * np.pi, bound="joint")
    joint = best_of(lambda: allocate(point), 3)
    tight = best_of(lambda: allocate(Designs(0.1, 4 * np.pi, np.radians(1.0), 9.80665,
                                             10 * np.pi, bound="tight")), 3)
    nodes = int(allocate(point).search_nodes.iloc[0])
    rows = [(f"joint grade, one allocation, default design ({nodes:,} boxes)", joint,
             "tight grade, closed form", tight, "<= 2 s", joint <= 2.0, None)]
    spun = Designs(0.1, 4 * np.pi, np.radians(1.0), 9.80665, 10 * np.pi, 50.0, bound="joint")
    hard = best_of(lambda: allocate(spun), 1)
    rows.append((f"joint grade, one allocation, |ω̇| = 50 rad/s² "
                 f"({int(allocate(spun).search_nodes.iloc[0]):,} boxes)", hard,
                 "the default design's", joint, "", True, None))
    arms = np.linspace(0.05, 0.3, 100)
    swept = best_of(lambda: allocate(Designs(arms, 4 * np.pi, np.radians(1.0), 9.80665,
                                             10 * np.pi, bound="joint")), 1)
    tight = best_of(lambda: allocate(Designs(arms, 4 * np.pi, np.radians(1.0), 9.80665,
                                             10 * np.pi, bound="tight")), 3)
    rows.append(("joint grade, 100 lever arms 5–30 cm (one process)", swept,
                 "tight grade, closed form", tight, "<= 60 s", swept <= 60.0, None))
    afresh = best_of(lambda: [allocate(Designs(arm, 4 * np.pi, np.radians(1.0), 9.80665,
                                               10 * np.pi, bound="joint")) for arm in arms], 1)
    rows.append(("joint grade, the same 100 lever arms, each warm-started from the one before",
                 swept, "each point allocated afresh", afresh, "", True, None))
    return rows


YIELD_SECONDS = 10.0
"""The target of one yield allocation (issue 26): a requirement a designer waits for, not a
batch job."""


def bench_yield(rng, bandwidth):
    """The yield grade: one allocation (designed, then certified on about 4,400 fresh units,
    each unit's worst state searched) beside one joint allocation of the same point, and the
    certified search of a unit's own worst case per unit."""
    rows = []
    for what, extra in (("default design", {}),
                        ("nine-unit, 50 mm, |ω̇| = 50 rad/s², Δω* 2 °/s",
                         {"layout": "nine", "lever_arm": "50 mm", "angular_accel": "50",
                          "rate_error": "2 deg/s"})):
        point = design_input.designs({"bound": "yield", **extra})
        joint = design_input.designs({"bound": "joint", **extra})
        took = best_of(lambda point=point: allocate(point), 2)
        units = int(allocate(point).units_drawn.iloc[0])
        rows.append((f"yield grade, one allocation, {what} (certified on {units:,} units)",
                     took, "one joint allocation", best_of(lambda joint=joint: allocate(joint), 2),
                     f"<= {YIELD_SECONDS:g} s", took <= YIELD_SECONDS, None))
    rows.append(_unit_search_row())
    return rows


def _unit_search_row():
    """The certified search of 4,000 units' own worst cases at the default design's yield
    sheet, per unit."""
    from gfimu_design.derivation.joint_allocation import model_of
    from gfimu_design.derivation.production import ProductionModel
    from gfimu_design.derivation.yield_allocation import check_units
    from gfimu_design.physics.worst_state_search import search

    designs = design_input.designs({"bound": "yield"})
    row = allocate(designs).iloc[0]
    t = np.array([row[key] for key in ("bias_m_s2", "scale_factor", "cross_axis",
                                       "noise_density_m_s2_per_rthz", "misalignment_tol_rad",
                                       "position_tol_m")])
    model = model_of(designs, 0)
    noise = float(t[3]) * model.noise_gain_rthz
    took = best_of(lambda: check_units(model, ProductionModel(), t, 4000, 1,
                                       float(designs.rate_error[0]), noise), 2)
    corners = best_of(lambda: search(model, t), 2)
    return (f"units' own certified worst cases, 4,000 units ({4000 / took:,.0f} units/s)",
            took, "the joint search of the same sheet (every unit of its box at once)",
            corners, "", True, None)


BASE_COMMIT = "183bba8"
"""The version that landed before issue 23 (the joint grade slow, silent and not the
default): its commands run beside this one's, from a git worktree of it, with the same
interpreter and packages."""
JOINT_COMMANDS = (
    ("requirements, default design", ["requirements"], ["requirements", "--bound", "joint"],
     5.0, 3),
    ("requirements, |ω̇| = 50 rad/s²", ["requirements", "--angular-accel", "50"],
     ["requirements", "--bound", "joint", "--angular-accel", "50"], 4.0, 2),
    ("sweep --bound joint, 100 lever arms 5–30 cm, 2 workers",
     ["sweep", "--bound", "joint", "--lever-arm", "5 cm:30 cm:100", "--workers", "2"],
     ["sweep", "--bound", "joint", "--lever-arm", "5 cm:30 cm:100", "--workers", "2"], 8.0, 1),
)
"""(what, this version's arguments, the old version's for the same sheet, the target ratio,
rounds): the old default was the paper grade, so its joint sheet is asked for by name."""


def bench_joint_commands(rng, bandwidth):
    """Whole commands of the joint grade, this version against BASE_COMMIT's, taking turns
    (each the best of its rounds; start-up and imports included)."""
    root = Path(__file__).resolve().parents[1]
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        base = Path(folder) / "base"
        subprocess.run(["git", "-C", str(root), "worktree", "add", "--detach", str(base),
                        BASE_COMMIT], check=True, capture_output=True)
        try:
            for what, new, old, goal, rounds in JOINT_COMMANDS:
                times = {}
                for _ in range(rounds):
                    for name, where, args in (("old", base, old), ("new", root, new)):
                        start = time.perf_counter()
                        subprocess.run([sys.executable, "-m", "gfimu_design", *args], check=True,
                                       capture_output=True, cwd=folder,
                                       env={**os.environ, "PYTHONPATH": str(where)})
                        times[name] = min(times.get(name, np.inf), time.perf_counter() - start)
                ratio = times["old"] / times["new"]
                rows.append((f"whole command: {what} (`{' '.join(new)}`)", times["new"],
                             f"{BASE_COMMIT}, `{' '.join(old)}`", times["old"],
                             f">= {goal:g}× faster", ratio >= goal, None))
        finally:
            subprocess.run(["git", "-C", str(root), "worktree", "remove", "--force", str(base)],
                           check=True, capture_output=True)
    return rows


# -- the verifier ---------------------------------------------------------------------------

def _per_sample_chunk(chunk):
    """The baseline: the random draw as it ran before (every error repeated per state, the
    readings (1) of each sample's real unit made anew), the same draws as run_chunk."""
    from gfimu_design.simulation import imperfect_units as iu

    allocated, rng = chunk.allocated, np.random.default_rng(chunk.seed)
    designs, block = allocated.designs, chunk.states
    estimator = iu.LeastSquaresEstimator.for_array(allocated.array)
    states = iu._sample_motion(np.random.default_rng(block.seed), iu._envelope_of(designs),
                               block.count, float(designs.omega_min[0]))
    unit_errors = iu._random_errors(rng, allocated, chunk.count, False)
    errors = {key: np.repeat(value, block.count, axis=0) for key, value in unit_errors.items()}
    sigma = allocated.tolerances["noise_density"] * np.sqrt(designs.noise.bandwidth_hz)
    limit = designs.noise.sigmas * sigma
    errors["noise"] = np.clip(rng.normal(size=(chunk.count * block.count,
                                               allocated.array.size)) * sigma, -limit, limit)
    motion = Motion(*(np.tile(getattr(states, f), (chunk.count, 1))
                      for f in ("specific_force", "omega", "angular_accel")))
    return iu._rate_errors(allocated, estimator, motion, errors), motion.omega


def bench_verification(rng, bandwidth):
    from gfimu_design.simulation.imperfect_units import Allocated, chunks, run_chunk

    designs = design_input.designs({"bound": "paper"})
    allocated = Allocated.from_row(designs, allocate(designs).iloc[0])
    units, states = 2000, 500
    tasks = chunks(allocated, units, states, 0)
    fast = best_of(lambda: [run_chunk(task) for task in tasks], 3)
    slow = best_of(lambda: [_per_sample_chunk(task) for task in tasks], 3)
    same = max(float(np.max(np.abs(run_chunk(t)[0] - _per_sample_chunk(t)[0])
                            / np.max(np.abs(_per_sample_chunk(t)[0])))) for t in tasks[:3])
    floor = best_of(lambda: np.random.default_rng(0).normal(size=(units * states, 6)), 3)
    return [(f"verifier, six-unit, {units} units × {states} states (10^6 samples; results "
             f"equal to {same:.1e} relative)", fast, "per-sample readings (the old path)", slow,
             ">= 8× faster", slow / fast >= 8.0,
             ("the normal draws of the noise (10^6 × 6)", floor))]


# -- start-up and memory (each in a fresh process) -----------------------------------------

def _command_time(argv, repeats=5) -> float:
    return best_of(lambda: subprocess.run(argv, check=True, capture_output=True), repeats)


START_UP_ROUNDS = 15
"""Start-ups are short, and a shared machine's noise is as large as the gap measured: each
command runs this many times, interleaved with the others, and its best is kept."""


def _interleaved_times(commands: dict, rounds: int = START_UP_ROUNDS) -> dict:
    """The best wall time of each command (name -> argv), the commands taking turns."""
    best = dict.fromkeys(commands, float("inf"))
    for _ in range(rounds):
        for name, argv in commands.items():
            start = time.perf_counter()
            subprocess.run(argv, check=True, capture_output=True)
            best[name] = min(best[name], time.perf_counter() - start)
    return best


def bench_startup(rng, bandwidth):
    cli = [str(Path(sys.executable).with_name("gfimu-design"))]
    runs = {"numpy": [sys.executable, "-c", "import numpy"], "--help": cli + ["--help"],
            "region": cli + ["region", "--lever-arm", "0.1 m", "--accel-error", "0.1 mg"]}
    times = _interleaved_times(runs)
    numpy_floor = times["numpy"]
    eager = _command_time([sys.executable, "-c", "import gfimu_design.cli, cvxpy, pandas, "
                                                 "matplotlib.pyplot"])
    rows = []
    for args in (["--help"], ["region"]):
        took = times[args[0]]
        rows.append((f"start-up: gfimu-design {' '.join(args[:1])} ({took / numpy_floor:.2f}× "
                     "import numpy)", took, "importing cvxpy, pandas, matplotlib too", eager,
                     "<= 1.5× import numpy", took <= 1.5 * numpy_floor,
                     ("python -c 'import numpy'", numpy_floor)))
    return rows


PEAK = """
import time
start = time.perf_counter()
{code}
print(time.perf_counter() - start)
"""
SAMPLE_S = 0.02


def _session_pss(sid: int) -> int:
    """Proportional set size (bytes) of every process of session ``sid``: the run and its
    workers, shared pages counted once (not each child's ru_maxrss, which counts the parent's
    pages it was forked with)."""
    total = 0
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if int((entry / "stat").read_text().rpartition(")")[2].split()[3]) != sid:
                continue
            for line in (entry / "smaps_rollup").read_text().splitlines():
                if line.startswith("Pss:"):
                    total += int(line.split()[1]) * 1024
        except (OSError, ValueError, IndexError):
            continue
    return total


SWEEP = """
import contextlib, io
from gfimu_design.cli import main
argv = ["sweep", "--lever-arm", "5 mm:300 mm:{arms}:log", "--omega-min", "1 rev/s:5 rev/s:{rates}",
        "--rate-error", "0.2 deg/s:2 deg/s:10", "--out", "{path}", "--workers", "2"]
with contextlib.redirect_stdout(io.StringIO()) as printed:
    assert main(argv) == 3  # its smallest lever arms are infeasible: exit 3, the table whole
assert str({arms} * {rates} * 10) in printed.getvalue().split()  # the points written
"""
OLD_SWEEP = """
from gfimu_design.io import design_input
from gfimu_design.execution.executors import LocalExecutor
from gfimu_design.derivation.sweep import sweep_tables
grid = design_input.grid({{"lever_arm": "5 mm:300 mm:1000:log",
                          "omega_min": "1 rev/s:5 rev/s:{rates}",
                          "rate_error": "0.2 deg/s:2 deg/s:10", "bound": "paper"}},
                         axes_allowed=True)
with LocalExecutor(2) as local, open("{path}", "w", encoding="utf-8", newline="") as handle:
    for index, table in enumerate(sweep_tables(grid, executor=local)):
        table.to_csv(handle, header=index == 0, index=False)  # formatted in the parent
"""

VERIFY = """
from gfimu_design.io import design_input
from gfimu_design.execution.executors import LocalExecutor
from gfimu_design.simulation.verification import verify_point
with LocalExecutor(2) as local:
    table = verify_point(design_input.designs({{}}), bounds=("tight",), units={units}, states=1000,
                   adversarial=0, executor=local)
assert table[table.draws == "random"].samples.iloc[0] == {units} * 1000
"""


def _peak(code: str, sample: bool = True) -> tuple[float, float]:
    """Wall time (s) and peak memory (MiB: the largest sampled total PSS of the process and
    its workers; 0 unless ``sample``, since sampling takes a share of a core from the run)
    of ``code`` run in a fresh interpreter."""
    process = subprocess.Popen([sys.executable, "-c", PEAK.format(code=code)],
                               stdout=subprocess.PIPE, text=True, start_new_session=True)
    peak = 0
    while sample and process.poll() is None:
        peak = max(peak, _session_pss(process.pid))
        time.sleep(SAMPLE_S)
    out = process.communicate()[0].split()
    if process.returncode:
        raise RuntimeError(f"benchmark run failed ({process.returncode})")
    return float(out[-1]), peak / 2**20


def bench_sweep_files(rng, bandwidth):
    """Rows per second of ``gfimu-design sweep --out`` end to end (2 processes; the start-up
    of the interpreter not counted, its imports counted), 10^6 points, beside the old path:
    pandas formatting every chunk in the parent; its floor, writing the file's bytes."""
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        old, _ = _peak(OLD_SWEEP.format(rates=100, path=Path(folder) / "old.csv"), False)
        writing = file_bandwidth(folder)
        for fmt, goal in (("csv", 2e5), ("parquet", 3e5)):
            path = Path(folder) / f"new.{fmt}"
            took = min(_peak(SWEEP.format(arms=1000, rates=100, path=path), False)[0]
                       for _ in range(3))
            size = path.stat().st_size
            rows.append((f"sweep --out FILE.{fmt}, 10^6 points ({1e6 / took:,.0f} rows/s)", took,
                         "pandas to_csv in the parent", old, f">= {goal:,.0f} rows/s",
                         1e6 / took >= goal, (f"writing its {size / 1e6:,.0f} MB at "
                                              f"{writing / 1e6:,.0f} MB/s", size / writing)))
    return rows


SCALING = {"sweep": [(50, 2), (500, 2), (1000, 10), (1000, 100), (1000, 1000)],
           "verify": [1, 10, 100, 1000, 10000]}
"""The sizes of the scaling runs, 10^3 … 10^7: a sweep's (lever arms, rates) with ten rate
tolerances, and a verification's units of 1000 states each."""
MEMORY_GOAL_MIB = 250


def bench_scaling():
    """Time and peak memory (each run in a fresh process, 2 workers) of a closed-form sweep
    streamed to CSV and of a verification, from 10^3 to 10^7 points or samples: rows of
    (what, size, time, peak)."""
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for arms, rates in SCALING["sweep"]:
            took, peak = _peak(SWEEP.format(arms=arms, rates=rates, path=Path(folder) / "s.csv"))
            rows.append(("sweep to CSV", arms * rates * 10, took, peak))
    for units in SCALING["verify"]:
        took, peak = _peak(VERIFY.format(units=units))
        rows.append(("verification", units * 1000, took, peak))
    return rows


def plot_scaling(rows, path):
    """Time and peak memory against size, one line a kind of run, as a PNG at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (times, peaks) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for what in dict.fromkeys(row[0] for row in rows):
        sizes, took, peak = zip(*[(size, t, p) for name, size, t, p in rows if name == what])
        times.loglog(sizes, took, "o-", label=what)
        peaks.semilogx(sizes, peak, "o-", label=what)
    peaks.axhline(MEMORY_GOAL_MIB, color="grey", linestyle="--", label="goal for a sweep")
    times.set(xlabel="points or samples", ylabel="wall time, s", title="time")
    peaks.set(xlabel="points or samples", ylabel="peak PSS, MiB", title="memory", ylim=(0, None))
    for axes in (times, peaks):
        axes.grid(True, which="both", alpha=0.3)
        axes.legend()
    figure.savefig(path, dpi=100)
    plt.close(figure)


PROFILE_TOP = 10


def profile_joint() -> list[str]:
    """Where the joint grade's time goes after issue 23: cProfile of one allocation at |ω̇|
    = 50 rad/s² (own time per function, the largest PROFILE_TOP), as markdown lines."""
    import cProfile
    import pstats

    spun = Designs(0.1, 4 * np.pi, np.radians(1.0), 9.80665, 10 * np.pi, 50.0, bound="joint")
    allocate(spun)  # imports and first calls outside the profile
    profiler = cProfile.Profile()
    profiler.runcall(allocate, spun)
    stats = pstats.Stats(profiler)
    total = stats.total_tt
    rows = sorted(stats.stats.items(), key=lambda item: -item[1][2])[:PROFILE_TOP]
    lines = ["", "## Profile of the joint grade", "",
             f"One allocation at |ω̇| = 50 rad/s² under cProfile ({total:.2f} s with the "
             "profiler's overhead), own time of the largest functions:", "",
             "| function | own time, s | share |", "|---|---:|---:|"]
    for (filename, line, name), (_, _, own, _, _) in rows:
        where = (f"{filename.split('gfimu_design/')[-1]}:{line} {name}"
                 if "gfimu_design/" in filename else name)
        lines.append(f"| `{where}` | {own:.3f} | {own / total:.0%} |")
    return lines


CALIBRATE_SECONDS = 10.0
"""The target of calibrating a 600 s recording (issue 40): a wait at the bench, per unit."""
RECORDING = Path(__file__).resolve().parents[1] / "tests" / "data" / "mimu4444" / "exp1.csv.gz"


def bench_calibration(rng, bandwidth):
    """A built unit's recording: calibrating the shared 600 s recording (24 accelerometers
    and their IMUs' gyroscopes, 62.5 Hz) beside reading it, and the rates' rigid-body fit of
    its moving samples beside the estimator (2) of every sample."""
    from gfimu_design.derivation.array_rates import rigid_fit
    from gfimu_design.derivation.self_calibration import calibrate, reference_rate, still_runs
    from gfimu_design.io.recordings import read_recording
    from gfimu_design.io.unit_files import load_unit
    from gfimu_design.physics.estimator import LeastSquaresEstimator

    unit = load_unit(Path(__file__).resolve().parents[1] / "examples" / "mimu4444.toml")
    read = best_of(lambda: read_recording(str(RECORDING), unit), 3)
    t, readings, gyro = read_recording(str(RECORDING), unit)
    took = best_of(lambda: calibrate(t, readings, unit, gyro, 9.80665), 3)
    moving = np.ones(len(t), dtype=bool)
    for run in still_runs(t, readings, reference_rate(gyro, unit.gyro_axes,
                                                      unit.gyro_range_rad_s)[0]):
        moving[run] = False
    fit = best_of(lambda: rigid_fit(readings, unit.array, moving), 3)
    estimator = LeastSquaresEstimator.for_array(unit.array)
    linear = best_of(lambda: estimator.estimate(readings), 3)
    return [(f"calibrate a 600 s recording ({len(t):,} samples × {readings.shape[1]})", took,
             "reading it (gzip CSV, checked)", read, f"<= {CALIBRATE_SECONDS:g} s",
             took <= CALIBRATE_SECONDS, None),
            (f"rates: the rigid-body fit of its {int(moving.sum()):,} moving samples", fit,
             f"estimator (2), all {len(t):,} samples", linear, "", True, None)]


GROUPS = (bench_model, bench_allocation, bench_joint, bench_yield, bench_joint_commands,
          bench_verification, bench_startup, bench_sweep_files, bench_calibration)
"""Each a function of (generator, memory bandwidth) giving speed rows: (what, time, compared
with, its time, target, met, floor: None or (what it is, its time))."""


def machine() -> str:
    cpu = next((line.split(":", 1)[1].strip() for line in
                Path("/proc/cpuinfo").read_text().splitlines() if "model name" in line),
               platform.processor() or "unknown CPU")
    return (f"{cpu}, {os.cpu_count()} cores; Python {platform.python_version()}, "
            f"numpy {np.__version__}; {platform.system()} {platform.release()}")


PERFORMANCE_MD = Path(__file__).resolve().parents[1] / "docs" / "performance.md"


def _ratio(ratio: float) -> str:
    """A ratio as the table shows it: one decimal from 1 up, two significant digits below."""
    return f"{ratio:,.1f}×" if ratio >= 1 else f"{ratio:.2g}×"


def write(rows, scaling, bandwidth, path=PERFORMANCE_MD):
    lines = [
        "# Performance",
        "",
        f"Machine: {machine()}; a core copies {bandwidth / 1e9:.1f} GB/s through memory.",
        f"Written by `benchmarks/run.py` on {time.strftime('%Y-%m-%d')}; best of "
        f"{REPEATS} runs (3 for the allocation and the sweeps to a file; start-ups best of "
        f"{START_UP_ROUNDS}, interleaved with the floor). A per-point loop is timed on "
        f"{LOOP_POINTS:,} points and scaled. The floor is what the hardware (or the solver, "
        "or the random numbers) leaves: the figure can come near it, not below.",
        "",
        "## Speed",
        "",
        "| what | time, s | compared with | its time, s | ratio | target | met | floor | "
        "its time, s | × floor |",
        "|---|---:|---|---:|---:|---|---|---|---:|---:|",
    ]
    for what, t, other, t_other, target, met, floor in rows:
        floor_cells = (f"{floor[0]} | {floor[1]:.4g} | {t / floor[1]:,.1f}×" if floor else
                       " | | ")
        lines.append(f"| {what} | {t:.4g} | {other} | {t_other:.4g} | {_ratio(t_other / t)} | "
                     f"{target} | {'yes' if met else 'NO'} | {floor_cells} |")
    largest = max((row for row in scaling if row[0] == "sweep to CSV"), key=lambda r: r[1])
    lines += [
        "",
        "## Scaling",
        "",
        "Time and peak memory of runs in a fresh process, 2 workers, from 10^3 to 10^7 points "
        "(a closed-form sweep streamed to CSV) or samples (a verification, its statistics "
        "kept). The peak is the summed proportional set size (PSS) of the process and its "
        "workers, sampled every 20 ms (single runs; about ±30 MiB here); the times include "
        "the imports and the workers' start (about 1 s).",
        "",
        f"Goal: the peak of a 10^7-point sweep within {MEMORY_GOAL_MIB} MiB: "
        f"{largest[3]:.0f} MiB, {'met' if largest[3] <= MEMORY_GOAL_MIB else 'NOT met'}.",
        "",
        "![time and memory against size](performance-scaling.png)",
        "",
        "| run | size | time, s | peak, MiB |",
        "|---|---:|---:|---:|",
    ]
    lines += [f"| {what} | {size:,} | {took:.4g} | {peak:.0f} |"
              for what, size, took, peak in scaling]
    lines += profile_joint()
    path.parent.mkdir(exist_ok=True)
    plot_scaling(scaling, path.with_name("performance-scaling.png"))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    generator = np.random.default_rng(0)
    bandwidth = memory_bandwidth()
    write([row for group in GROUPS for row in group(generator, bandwidth)], bench_scaling(),
          bandwidth)
