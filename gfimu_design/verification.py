"""Proof by simulation: imperfect units in motion, through the exact reading model, against
the requirement they were allocated.

For a design (array, lever arm, allocated tolerances, motion envelope) :func:`simulate` draws
imperfect units and motion states, computes the exact nonlinear readings (1) of the real units
(8)–(9) with their sensor errors, runs the estimator of the nominal array, and returns the rate
error of every component whose magnitude is at least ω* (as (3) is stated).

Draws, seeded and vectorised:

``random``
    Per unit, constant: δp uniform in the ball |δp| ≤ η, δλ and δμ uniform in [−ε, ε], bias,
    scale-factor and cross-axis errors uniform within their tolerances (the cross-axis error
    as a vector orthogonal to the axis); per epoch, noise of σ = N·sqrt(B) clipped at k·σ (the
    bound the budget assumes). Motion uniform in the envelope, half of it on its boundary.
    For an ``rss`` budget every term is instead Gaussian with its tolerance as k·σ.
``adversarial``
    Per sample, the worst corner of the error box for one rate component: every error term of
    every accelerometer at its tolerance, signed like the estimator's gain for that component
    and like the term's first-order sensitivity in that motion state; motion on the envelope's
    boundary with the component at exactly ω*, where (3) is largest.

:func:`verify` allocates a design point in each bound grade, simulates each allocation, and
gives the verdict with its margin: for a worst-case budget no sample may exceed Δω*; for an
RSS budget the violation rate is set against the promised two-sided k-σ rate.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from .allocation import allocate
from .array import AccelerometerArray
from .designs import Designs
from .envelope import MotionEnvelope
from .estimator import SQUARES, LeastSquaresEstimator
from .errors import InputError
from .executors import LocalExecutor
from .readings import Motion
from .tolerances import TOLERANCE_KEYS, Tolerance

CHUNK_SAMPLES = 1 << 15
DEFAULT_UNITS = 200
DEFAULT_STATES = 500
DEFAULT_ADVERSARIAL = 20000
DEFAULT_SEED = 20261212
PERCENTILE = 99.9
VERIFY_COLUMNS = ("bound", "status", "draws", "samples", "components", "rate_error_rad_s",
                  "omega_min_rad_s", "max_rate_error_rad_s", "p999_rate_error_rad_s",
                  "fraction_above", "promised_fraction", "margin", "worst_to_prediction",
                  "verdict", "lever_arm_m", "total_error_m_s2", "accel_error_budget_m_s2",
                  *TOLERANCE_KEYS.values())


@dataclass(frozen=True)
class Allocated:
    """One allocated design: the nominal array at its size, tolerances (SI), the envelope."""

    array: AccelerometerArray
    tolerances: dict
    designs: Designs  # the single design point it was allocated for

    @classmethod
    def from_row(cls, designs: Designs, row: pd.Series) -> Allocated:
        """From a design point and its allocation row (``allocate(...).iloc[0]``)."""
        array = AccelerometerArray(designs.layout.positions * float(row.lever_arm_m),
                                   designs.layout.axes)
        return cls(array, {name: float(row[key]) for name, key in TOLERANCE_KEYS.items()},
                   designs)


def _unit_vectors(rng, shape):
    x = rng.normal(size=shape + (3,))
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _orthogonal(vectors, axes):
    """The part of ``vectors`` orthogonal to ``axes`` (both (..., 3))."""
    return vectors - np.sum(vectors * axes, -1, keepdims=True) * axes


def _unit(vectors):
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.divide(vectors, norm, out=np.zeros_like(vectors), where=norm > 0)


def _tangents(axes):
    """The tangent vectors t_λ = ∂e/∂λ and t_μ = ∂e/(sin λ ∂μ) of axes, and sin λ."""
    lam = np.arccos(np.clip(axes[..., 1], -1.0, 1.0))
    mu = np.arctan2(axes[..., 2], axes[..., 0])
    t_lam = np.stack([np.cos(lam) * np.cos(mu), -np.sin(lam), np.cos(lam) * np.sin(mu)], -1)
    t_mu = np.stack([-np.sin(mu), np.zeros_like(mu), np.cos(mu)], -1)
    return t_lam, t_mu, np.sin(lam)


def _force_at(motion: Motion, positions):
    """Specific force a(p) = W0 + [ω̇, p] + [ω, [ω, p]] at positions (N, n, 3)."""
    w, wdot = motion.omega[:, None, :], motion.angular_accel[:, None, :]
    return motion.specific_force[:, None, :] + np.cross(wdot, positions) + np.cross(
        w, np.cross(w, positions))


def _sample_motion(rng, envelope, count, omega_min, component=None):
    """Motion states: uniform in the envelope, half on its boundary; or, for an adversarial
    draw of ``component``, on the boundary with that component at ±ω*."""
    if component is None:
        inside = envelope.sample(rng, count // 2)
        edge = envelope.sample(rng, count - count // 2, on_boundary=True)
        return Motion(*(np.vstack([getattr(inside, f), getattr(edge, f)])
                        for f in ("specific_force", "omega", "angular_accel")))
    motion = envelope.sample(rng, count, on_boundary=True)
    omega = motion.omega
    rest = np.sqrt(max(envelope.omega_max**2 - omega_min**2, 0.0))
    others = [j for j in range(3) if j != component]
    direction = _unit(omega[:, others] + 1e-300)
    omega = np.zeros_like(omega)
    omega[:, component] = rng.choice([-1.0, 1.0], count) * omega_min
    omega[:, others] = rest * direction
    return Motion(motion.specific_force, omega, motion.angular_accel)


def _random_errors(rng, allocated: Allocated, count: int, statistical: bool):
    """The constant installation and sensor errors of ``count`` random units (noise, per
    epoch, is drawn apart)."""
    t, n = allocated.tolerances, allocated.array.size
    axes = allocated.array.axes
    k = allocated.designs.noise.sigmas
    if statistical:
        def draw(limit, shape):
            return rng.normal(scale=limit / k, size=shape)
        dp = rng.normal(scale=t["position"] / k / math.sqrt(3.0), size=(count, n, 3))
    else:
        def draw(limit, shape):
            return rng.uniform(-limit, limit, size=shape)
        dp = t["position"] * _unit_vectors(rng, (count, n)) * rng.uniform(
            size=(count, n, 1)) ** (1 / 3)
    cross = _orthogonal(_unit_vectors(rng, (count, n)), axes)
    cross = _unit(cross) * np.abs(draw(t["cross_axis"], (count, n, 1)))
    return {"dp": dp, "dlam": draw(t["misalignment"], (count, n)),
            "dmu": draw(t["misalignment"], (count, n)), "bias": draw(t["bias"], (count, n)),
            "scale": draw(t["scale_factor"], (count, n)), "cross": cross}


def _adversarial_errors(allocated: Allocated, motion: Motion, gains_sign: np.ndarray):
    """Per sample, every error term at its tolerance, signed to push δ(ω_j²) one way.

    ``gains_sign`` (N, n) is ±sign of the estimator's row for the component. Each term takes
    the sign that makes its first-order contribution to the reading carry that sign."""
    t = allocated.tolerances
    p, e = allocated.array.positions, allocated.array.axes
    force = _force_at(motion, p)
    along = np.sum(force * e, -1)
    t_lam, t_mu, sin_lam = _tangents(e)
    w = motion.omega[:, None, :]
    gradient = (np.sum(w * e, -1, keepdims=True) * w - np.cross(motion.angular_accel[:, None, :],
                                                                 e)
                - np.sum(w * w, -1, keepdims=True) * e)
    k = allocated.designs.noise.sigmas
    sigma = t["noise_density"] * math.sqrt(allocated.designs.noise.bandwidth_hz)
    s = gains_sign
    return {"dp": s[..., None] * t["position"] * _unit(gradient),
            "dlam": s * t["misalignment"] * np.sign(np.sum(force * t_lam, -1)),
            "dmu": s * t["misalignment"] * np.sign(np.sum(force * t_mu, -1)) * (sin_lam > 0),
            "bias": s * t["bias"], "scale": s * t["scale_factor"] * np.sign(along),
            "cross": s[..., None] * t["cross_axis"] * _unit(_orthogonal(force, e)),
            "noise": s * k * sigma}


def _rate_errors(allocated: Allocated, estimator, motion: Motion, errors: dict) -> np.ndarray:
    """|ω̂_j| − |ω_j| (N, 3) for real units with ``errors``, through readings (1)."""
    real = allocated.array.perturbed(errors["dp"], errors["dlam"], errors["dmu"])
    force = _force_at(motion, real.positions)
    true = np.sum(force * real.axes, -1)  # (1): A = (a(p*), e*), as readings() computes it
    sensor = (errors["bias"] + errors["scale"] * true + np.sum(errors["cross"] * force, -1)
              + errors["noise"])
    x = (true + sensor) @ estimator.rows.T
    return np.sqrt(np.maximum(x[:, SQUARES], 0.0)) - np.abs(motion.omega)


@dataclass(frozen=True)
class Chunk:
    """One task of a simulation: ``count`` random units (paired with every state of
    ``motion``) or ``count`` adversarial samples of ``component``, with its own seed."""

    allocated: Allocated
    draws: str
    count: int
    seed: np.random.SeedSequence
    motion: Motion | None = None
    component: int = 0


def _run(chunk: Chunk) -> tuple[np.ndarray, np.ndarray]:
    """The rate errors (N, 3) and true rates (N, 3) of one chunk."""
    allocated, rng = chunk.allocated, np.random.default_rng(chunk.seed)
    designs = allocated.designs
    estimator = LeastSquaresEstimator.for_array(allocated.array)
    if chunk.draws == "adversarial":
        motion = _sample_motion(rng, _envelope_of(designs), chunk.count,
                                float(designs.omega_min[0]), chunk.component)
        sign = rng.choice([-1.0, 1.0], (chunk.count, 1)) * np.sign(
            estimator.rows[SQUARES][chunk.component])[None, :]
        errors = _adversarial_errors(allocated, motion, sign)
        return _rate_errors(allocated, estimator, motion, errors), motion.omega
    states = chunk.motion.omega.shape[0]
    unit_errors = _random_errors(rng, allocated, chunk.count, designs.combination == "rss")
    errors = {key: np.repeat(value, states, axis=0) for key, value in unit_errors.items()}
    sigma = allocated.tolerances["noise_density"] * math.sqrt(designs.noise.bandwidth_hz)
    noise = rng.normal(size=(chunk.count * states, allocated.array.size)) * sigma
    limit = designs.noise.sigmas * sigma
    errors["noise"] = noise if designs.combination == "rss" else np.clip(noise, -limit, limit)
    motion = Motion(*(np.tile(getattr(chunk.motion, f), (chunk.count, 1))
                      for f in ("specific_force", "omega", "angular_accel")))
    return _rate_errors(allocated, estimator, motion, errors), motion.omega


def chunks(allocated: Allocated, units: int = DEFAULT_UNITS, states: int = DEFAULT_STATES,
           adversarial: int = DEFAULT_ADVERSARIAL, seed: int = DEFAULT_SEED,
           chunk: int = CHUNK_SAMPLES) -> list[Chunk]:
    """The tasks of a simulation, each seeded from ``seed`` by its place (SeedSequence), so
    the result is the same whichever executor runs them, in whichever order."""
    motion_seed, random_seed, adversarial_seed = np.random.SeedSequence(seed).spawn(3)
    designs = allocated.designs
    motion = _sample_motion(np.random.default_rng(motion_seed), _envelope_of(designs), states,
                            float(designs.omega_min[0]))
    per_chunk = max(1, chunk // states)
    unit_counts = [min(per_chunk, units - start) for start in range(0, units, per_chunk)]
    adversarial_counts = [min(chunk, adversarial - start)
                          for start in range(0, adversarial, chunk)]
    tasks = [Chunk(allocated, "random", count, child, motion)
             for count, child in zip(unit_counts, random_seed.spawn(len(unit_counts)))]
    tasks += [Chunk(allocated, "adversarial", count, child, component=index % 3)
              for index, (count, child) in enumerate(
                  zip(adversarial_counts, adversarial_seed.spawn(len(adversarial_counts))))]
    return tasks


def simulate(allocated: Allocated, units: int = DEFAULT_UNITS, states: int = DEFAULT_STATES,
             adversarial: int = DEFAULT_ADVERSARIAL, seed: int = DEFAULT_SEED,
             chunk: int = CHUNK_SAMPLES, executor=None
             ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Rate errors and true rates of random (units × states) and adversarial samples, all
    kept: ``{"random": (errors, omega), "adversarial": (errors, omega)}``, arrays (N, 3).
    For big runs, :func:`verify` keeps statistics only."""
    tasks = chunks(allocated, units, states, adversarial, seed, chunk)
    runner = executor or LocalExecutor(1)
    found = {}
    for task, (errors, omega) in zip(tasks, runner.map(_run, tasks)):
        found.setdefault(task.draws, ([], []))
        found[task.draws][0].append(errors)
        found[task.draws][1].append(omega)
    return {draws: (np.vstack(err), np.vstack(om)) for draws, (err, om) in found.items()}


def _envelope_of(designs: Designs):
    """The (scalar) motion envelope of a single design point."""
    return MotionEnvelope(float(designs.specific_force[0]), float(designs.omega_max[0]),
                          float(designs.angular_accel[0]))


@dataclass(frozen=True)
class RateErrorStats:
    """Mergeable statistics of the rate errors of components ≥ ω*: counts, the largest error,
    the largest ratio to the exact first-order prediction, and the ``keep`` largest errors
    (enough for an exact 99.9th percentile), so that memory stays bounded."""

    samples: int
    components: int
    above: int
    worst: float
    worst_ratio: float
    top: np.ndarray

    @classmethod
    def of(cls, errors, omega, allocated: Allocated, total_error: float, keep: int):
        """The statistics of one chunk's errors and true rates."""
        designs = allocated.designs
        counted = np.abs(omega) >= float(designs.omega_min[0]) * (1 - 1e-12)
        err = np.abs(errors[counted])
        gains = np.broadcast_to(LeastSquaresEstimator.for_array(
            allocated.array).rate_error_gains(), omega.shape)[counted]
        ratio = err * np.abs(omega[counted]) / (gains * total_error)
        largest = err if err.size <= keep else np.partition(err, err.size - keep)[-keep:]
        return cls(len(errors), int(err.size), int(np.sum(err > float(designs.rate_error[0]))),
                   float(err.max(initial=0.0)), float(ratio.max(initial=0.0)),
                   -np.sort(-largest))

    def merge(self, other: RateErrorStats, keep: int) -> RateErrorStats:
        """The statistics of both sets of samples together."""
        return RateErrorStats(self.samples + other.samples, self.components + other.components,
                              self.above + other.above, max(self.worst, other.worst),
                              max(self.worst_ratio, other.worst_ratio),
                              -np.sort(-np.concatenate([self.top, other.top]))[:keep])

    def percentile(self, q: float) -> float:
        """The q-th percentile of all errors (numpy's linear interpolation), from the top."""
        position = q / 100.0 * (self.components - 1)
        low = int(math.floor(position))
        at_low = self.components - 1 - low  # its place among the largest, descending
        if at_low >= len(self.top):
            raise ValueError("too few of the largest errors kept for this percentile")
        above = self.top[at_low - 1] if at_low >= 1 else self.top[0]
        return float(self.top[at_low] + (position - low) * (above - self.top[at_low]))

    def summary(self, rate_error: float) -> dict:
        """The columns of a verification row."""
        if not self.components:
            return {"samples": self.samples, "components": 0}
        return {"samples": self.samples, "components": self.components,
                "max_rate_error_rad_s": self.worst,
                "p999_rate_error_rad_s": self.percentile(PERCENTILE),
                "fraction_above": self.above / self.components,
                "margin": rate_error / self.worst if self.worst > 0 else math.inf,
                "worst_to_prediction": self.worst_ratio}


def _chunk_statistics(job) -> tuple[str, RateErrorStats]:
    """A task of :func:`verify`: one chunk simulated and reduced to its statistics."""
    task, total_error, keep = job
    errors, omega = _run(task)
    return task.draws, RateErrorStats.of(errors, omega, task.allocated, total_error, keep)


def promised_fraction(designs: Designs) -> float:
    """The violation rate an RSS budget promises: two-sided k-σ, 2·(1 − Φ(k)); 0 for worst."""
    if designs.combination != "rss":
        return 0.0
    return math.erfc(designs.noise.sigmas / math.sqrt(2.0))


def verdict(stats: dict, designs: Designs) -> str:
    """``met with 2.3× margin`` / ``exceeded: 0.1 % of samples above Δω*`` for its draws."""
    if not stats.get("components"):
        return "no component reached ω*"
    if designs.combination == "rss":
        promised = promised_fraction(designs)
        word = "met" if stats["fraction_above"] <= promised else "exceeded"
        return (f"{word}: {stats['fraction_above']:.3%} of components above Δω*, "
                f"{promised:.3%} promised")
    if stats["fraction_above"] == 0.0:
        return f"met with {stats['margin']:.3g}× margin"
    return (f"exceeded: worst {1 / stats['margin']:.4g}× Δω*, {stats['fraction_above']:.3%} "
            f"of components above")


def verify(designs: Designs, tolerances: dict[str, Tolerance] | None = None,
           bounds=("paper", "tight", "search"), units: int = DEFAULT_UNITS,
           states: int = DEFAULT_STATES, adversarial: int = DEFAULT_ADVERSARIAL,
           seed: int = DEFAULT_SEED, executor=None) -> pd.DataFrame:
    """Allocate one design point in each bound grade and prove each allocation by simulation.

    One row per grade and kind of draw (``random``, ``adversarial``, ``all``); columns
    VERIFY_COLUMNS. An infeasible grade is a row with its status. Chunks of samples run on
    ``executor`` (default: this process) and are reduced to statistics as they come, so
    memory stays bounded; the result does not depend on the executor.
    """
    runner = executor or LocalExecutor(1)
    if designs.count != 1:
        raise InputError("designs", "a single design point to verify", f"{designs.count}")
    for name, value in (("units", units), ("states", states), ("adversarial", adversarial)):
        if not isinstance(value, int) or value < (0 if name == "adversarial" else 1):
            raise InputError(name, "a whole number of samples >= 1", value)
    rows = []
    for bound in bounds:
        graded = replace(designs, bound=bound)
        row = allocate(graded, tolerances).iloc[0]
        base = {"bound": bound, "status": row.status,
                "rate_error_rad_s": float(designs.rate_error[0]),
                "omega_min_rad_s": float(designs.omega_min[0]),
                "promised_fraction": promised_fraction(designs),
                "lever_arm_m": row.lever_arm_m, "total_error_m_s2": row.total_error_m_s2,
                "accel_error_budget_m_s2": row.accel_error_budget_m_s2,
                **{key: row[key] for key in TOLERANCE_KEYS.values()}}
        if row.status not in ("optimal", "optimal_inaccurate"):
            rows.append({**base, "draws": "none", "samples": 0, "verdict": row.reason})
            continue
        allocated = Allocated.from_row(graded, row)
        tasks = chunks(allocated, units, states, adversarial, seed)
        keep = int(math.ceil((1 - PERCENTILE / 100) * 3 * (units * states + adversarial))) + 2
        found = {}
        jobs = [(task, float(row.total_error_m_s2), keep) for task in tasks]
        for draws, stats in runner.map(_chunk_statistics, jobs):
            found[draws] = found[draws].merge(stats, keep) if draws in found else stats
        found["all"] = functools.reduce(lambda a, b: a.merge(b, keep), list(found.values()))
        for draws, stats in found.items():
            summary = stats.summary(float(designs.rate_error[0]))
            rows.append({**base, "draws": draws, **summary,
                         "verdict": verdict(summary, designs)})
    return pd.DataFrame(rows, columns=list(VERIFY_COLUMNS))
