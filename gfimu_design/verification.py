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

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .array import AccelerometerArray
from .designs import Designs
from .estimator import SQUARES, LeastSquaresEstimator
from .errors import InputError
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


def simulate(allocated: Allocated, units: int = DEFAULT_UNITS, states: int = DEFAULT_STATES,
             adversarial: int = DEFAULT_ADVERSARIAL, seed: int = DEFAULT_SEED,
             chunk: int = CHUNK_SAMPLES) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Rate errors and true rates of random (units × states) and adversarial samples.

    Returns ``{"random": (errors, omega), "adversarial": (errors, omega)}``, arrays (N, 3).
    Random units are drawn per chunk of units and paired with every motion state.
    """
    designs = allocated.designs
    estimator = LeastSquaresEstimator.for_array(allocated.array)
    envelope = _envelope_of(designs)
    omega_min = float(designs.omega_min[0])
    statistical = designs.combination == "rss"
    rng = np.random.default_rng(seed)
    motion = _sample_motion(rng, envelope, states, omega_min)
    units_per_chunk = max(1, chunk // states)
    found = {"random": ([], []), "adversarial": ([], [])}
    for start in range(0, units, units_per_chunk):
        count = min(units_per_chunk, units - start)
        unit_errors = _random_errors(rng, allocated, count, statistical)
        noise = rng.normal(size=(count * states, allocated.array.size))
        paired = Motion(*(np.tile(getattr(motion, f), (count, 1))
                          for f in ("specific_force", "omega", "angular_accel")))
        errors = {key: np.repeat(value, states, axis=0) for key, value in unit_errors.items()}
        sigma = allocated.tolerances["noise_density"] * math.sqrt(designs.noise.bandwidth_hz)
        errors["noise"] = noise * sigma if statistical else np.clip(
            noise * sigma, -designs.noise.sigmas * sigma, designs.noise.sigmas * sigma)
        found["random"][0].append(_rate_errors(allocated, estimator, paired, errors))
        found["random"][1].append(paired.omega)
    gains = estimator.rows[SQUARES]
    for start in range(0, adversarial, chunk):
        count = min(chunk, adversarial - start)
        component = (start // chunk) % 3
        adverse = _sample_motion(rng, envelope, count, omega_min, component)
        sign = rng.choice([-1.0, 1.0], (count, 1)) * np.sign(gains[component])[None, :]
        errors = _adversarial_errors(allocated, adverse, sign)
        found["adversarial"][0].append(_rate_errors(allocated, estimator, adverse, errors))
        found["adversarial"][1].append(adverse.omega)
    return {draws: (np.vstack(err), np.vstack(om)) for draws, (err, om) in found.items()
            if err}


def _envelope_of(designs: Designs):
    """The (scalar) motion envelope of a single design point."""
    from .envelope import MotionEnvelope

    return MotionEnvelope(float(designs.specific_force[0]), float(designs.omega_max[0]),
                          float(designs.angular_accel[0]))


def _statistics(errors, omega, allocated: Allocated, row) -> dict:
    """Max, 99.9th percentile and fraction above Δω* of the errors of components ≥ ω*."""
    designs = allocated.designs
    omega_min, rate_error = float(designs.omega_min[0]), float(designs.rate_error[0])
    counted = np.abs(omega) >= omega_min * (1 - 1e-12)
    err = np.abs(errors[counted])
    gains = LeastSquaresEstimator.for_array(allocated.array).rate_error_gains()
    prediction = (np.broadcast_to(gains, omega.shape)[counted] * row.total_error_m_s2
                  / np.abs(omega[counted]))
    if err.size == 0:
        return {"components": 0}
    worst = float(err.max())
    return {"components": int(err.size), "max_rate_error_rad_s": worst,
            "p999_rate_error_rad_s": float(np.percentile(err, PERCENTILE)),
            "fraction_above": float(np.mean(err > rate_error)),
            "margin": rate_error / worst if worst > 0 else math.inf,
            "worst_to_prediction": float(np.max(err / prediction))}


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
           seed: int = DEFAULT_SEED) -> pd.DataFrame:
    """Allocate one design point in each bound grade and prove each allocation by simulation.

    One row per grade and kind of draw (``random``, ``adversarial``, ``all``); columns
    VERIFY_COLUMNS. An infeasible grade is a row with its status.
    """
    from dataclasses import replace

    from .allocation import allocate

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
        found = simulate(allocated, units, states, adversarial, seed)
        found["all"] = tuple(np.vstack([found[d][i] for d in found]) for i in (0, 1))
        for draws, (errors, omega) in found.items():
            stats = _statistics(errors, omega, allocated, row)
            rows.append({**base, "draws": draws, "samples": len(errors), **stats,
                         "verdict": verdict(stats, designs)})
    return pd.DataFrame(rows, columns=list(VERIFY_COLUMNS))
