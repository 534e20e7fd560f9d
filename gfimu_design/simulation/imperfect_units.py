"""Imperfect units in motion: installation and sensor errors drawn within their tolerances,
at random and adversarially, through the exact reading model (1) and the estimator.

For a design (array, lever arm, allocated tolerances, motion envelope) :func:`simulate` draws
imperfect units and motion states, computes the exact nonlinear readings (1) of the real units
(8)–(9) with their sensor errors, runs the estimator of the nominal array, and returns the rate
error of every component whose magnitude is at least ω* (as (3) is stated).

Draws, seeded and vectorised:

``random``
    Per unit, constant: δp uniform in the ball |δp| ≤ η, each axis tilted uniformly within
    the cone of half-angle ε about it (the residual misalignment of
    :mod:`gfimu_design.physics.reading_change`), bias, scale-factor and cross-axis errors
    uniform within their tolerances (the cross-axis error as a vector orthogonal to the real
    axis); per epoch, noise of σ = N·sqrt(B) clipped at k·σ (the bound the budget assumes).
    Motion uniform in the envelope, half of it on its boundary.
    For an ``rss`` budget every term is instead Gaussian with its tolerance as k·σ.
``adversarial``
    Per sample, the worst corner of the error box for one rate component: every error term of
    every accelerometer at its tolerance, signed like the estimator's gain for that component
    and like the term's first-order sensitivity in that motion state; motion on the envelope's
    boundary, half of it with the component at exactly ω* (where (3) is largest), half at
    every rate from ω* to the envelope's largest (log-uniform: the nonlinear estimator's
    worst need not be at ω*).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..derivation.design_points import Designs
from ..derivation.tolerances import TOLERANCE_KEYS
from ..errors import InputError
from ..physics.array import AccelerometerArray, tilted_axes
from ..physics.envelope import MotionEnvelope
from ..physics.estimator import SQUARES, LeastSquaresEstimator, design_rows, unknowns
from ..physics.readings import Motion
from ..physics.witness import corner_errors, imperfect_readings, orthogonal, unit
from .defaults import DEFAULT_ADVERSARIAL, DEFAULT_SEED, DEFAULT_STATES, DEFAULT_UNITS

CHUNK_SAMPLES = 1 << 15
MAX_SAMPLES = 10**9  # per bound grade: about 20 min on 2 cores, statistics of 24 MB
BLOCK_KEY = 2**31  # spawn-key mark of a derived block seed (spawned children use 0, 1, …)

@dataclass(frozen=True)
class Allocated:
    """One allocated design: the nominal array at its size, tolerances (SI), the envelope."""

    array: AccelerometerArray
    tolerances: dict
    designs: Designs  # the single design point it was allocated for

    @classmethod
    def from_row(cls, designs: Designs, row) -> Allocated:
        """From a design point and its allocation row (``allocate(...).iloc[0]``)."""
        array = AccelerometerArray(designs.layout.positions * float(row.lever_arm_m),
                                   designs.layout.axes)
        return cls(array, {name: float(row[key]) for name, key in TOLERANCE_KEYS.items()},
                   designs)


def _unit_vectors(rng, shape):
    x = rng.normal(size=shape + (3,))
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _sample_motion(rng, envelope, count, omega_min, component=None):
    """Motion states: uniform in the envelope, half on its boundary; or, for an adversarial
    draw of ``component``, on the boundary with that component at ±ω* (half of them) or at a
    larger rate up to the largest (the other half)."""
    if component is None:
        inside = envelope.sample(rng, count // 2)
        edge = envelope.sample(rng, count - count // 2, on_boundary=True)
        return Motion(*(np.vstack([getattr(inside, f), getattr(edge, f)])
                        for f in ("specific_force", "omega", "angular_accel")))
    motion = envelope.sample(rng, count, on_boundary=True)
    omega = motion.omega
    others = [j for j in range(3) if j != component]
    direction = unit(omega[:, others] + 1e-300)
    signs = rng.choice([-1.0, 1.0], count)
    magnitude = np.full(count, float(omega_min))
    spread = count // 2  # the second half at every rate from ω* to the largest, log-uniform
    magnitude[count - spread:] *= (envelope.omega_max / omega_min) ** rng.uniform(0, 1, spread)
    omega = np.zeros_like(omega)
    omega[:, component] = signs * magnitude
    omega[:, others] = np.sqrt(np.maximum(envelope.omega_max**2 - magnitude**2, 0.0))[:, None] \
        * direction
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
    toward = unit(orthogonal(_unit_vectors(rng, (count, n)), axes))
    if statistical:  # two independent tilts ⊥ e, each of σ = ε/k
        tilt = orthogonal(rng.normal(scale=t["misalignment"] / k, size=(count, n, 3)), axes)
    else:  # uniform over the disc of tilts (the cone's cross-section)
        tilt = toward * t["misalignment"] * np.sqrt(rng.uniform(size=(count, n, 1)))
    real_axes = tilted_axes(np.broadcast_to(axes, tilt.shape), tilt)
    cross = unit(orthogonal(_unit_vectors(rng, (count, n)), real_axes))
    cross = cross * np.abs(draw(t["cross_axis"], (count, n, 1)))
    return {"dp": dp, "tilt": tilt, "bias": draw(t["bias"], (count, n)),
            "scale": draw(t["scale_factor"], (count, n)), "cross": cross}


def _adversarial_errors(allocated: Allocated, motion: Motion, gains_sign: np.ndarray):
    """Per sample, every error term at its tolerance, signed to push δ(ω_j²) one way: the
    corner pattern of a witness (:func:`gfimu_design.physics.witness.corner_errors`)."""
    noise = allocated.designs.noise
    sigma = allocated.tolerances["noise_density"] * math.sqrt(noise.bandwidth_hz)
    return corner_errors(allocated.array, allocated.tolerances, sigma, noise.sigmas, motion,
                         gains_sign)


def _rate_errors(allocated: Allocated, estimator, motion: Motion, errors: dict) -> np.ndarray:
    """|ω̂_j| − |ω_j| (N, 3) for real units with ``errors``, through readings (1)."""
    _, true, sensor = imperfect_readings(allocated.array, motion, errors)
    x = (true + sensor) @ estimator.rows.T
    return np.sqrt(np.maximum(x[:, SQUARES], 0.0)) - np.abs(motion.omega)


@dataclass(frozen=True)
class StateBlock:
    """Motion states of the random draw, ``count`` of them sampled from ``seed`` in the task
    that needs them; ``index`` 0 is the first block (every state when they fit one)."""

    seed: np.random.SeedSequence
    count: int
    index: int = 0


@dataclass(frozen=True)
class Chunk:
    """One task of a simulation: ``count`` random units (paired with every state of their
    ``states`` block) or ``count`` adversarial samples of ``component``, with its own seed."""

    allocated: Allocated
    draws: str
    count: int
    seed: np.random.SeedSequence
    states: StateBlock | None = None
    component: int = 0


def _derived(seed: np.random.SeedSequence, index: int) -> np.random.SeedSequence:
    """A seed for block ``index`` of what ``seed`` seeds, apart from its spawned children."""
    return np.random.SeedSequence(seed.entropy, spawn_key=(*seed.spawn_key, BLOCK_KEY, index))


def run_chunk(chunk: Chunk) -> tuple[np.ndarray, np.ndarray]:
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
    block = chunk.states
    assert block is not None, "a random chunk carries its block of states"
    states = _sample_motion(np.random.default_rng(block.seed), _envelope_of(designs),
                            block.count, float(designs.omega_min[0]))
    unit_errors = _random_errors(rng, allocated, chunk.count, designs.combination == "rss")
    if block.index:  # the same units in another block of states: noise of other epochs
        rng = np.random.default_rng(_derived(chunk.seed, block.index))
    sigma = allocated.tolerances["noise_density"] * math.sqrt(designs.noise.bandwidth_hz)
    noise = rng.normal(size=(chunk.count, block.count, allocated.array.size))
    noise *= sigma  # in place, as below: the noise is the largest array of a chunk
    if designs.combination != "rss":
        limit = designs.noise.sigmas * sigma
        np.clip(noise, -limit, limit, out=noise)
    squares = _unit_squares(allocated, estimator, unit_errors, states, noise)
    errors = np.sqrt(np.maximum(squares, 0.0, out=squares), out=squares)
    errors -= np.abs(states.omega)
    return errors.reshape(-1, 3), np.tile(states.omega, (chunk.count, 1))


def _unit_squares(allocated: Allocated, estimator, errors: dict, states: Motion, noise):
    """ω̂_j² (units, N, 3) of random units in N motion states, through readings (1).

    A real unit's readings are linear in the state's unknowns x (W0, ω̇, the products ω_jω_k):
    ``A = ((1 + s)·H_e + H_c)·x + b + noise``, with H_e the design matrix of its real positions
    and axes (8)–(9) and H_c that of its cross-axis error vectors (estimator.design_rows);
    so the geometry is made once per unit and each state costs one small product.
    """
    real = allocated.array.installed(errors["dp"], errors["tilt"])
    sensitivity = ((1.0 + errors["scale"])[..., None] * design_rows(real.positions, real.axes)
                   + design_rows(real.positions, errors["cross"]))  # (units, n, 12)
    to_squares = estimator.rows[SQUARES]  # (3, n)
    gains = np.matmul(to_squares, sensitivity)  # (units, 3, 12)
    offsets = errors["bias"] @ to_squares.T  # (units, 3)
    return (unknowns(states) @ gains.transpose(0, 2, 1) + offsets[:, None, :]
            + noise @ to_squares.T)


def check_sampling(units: int, states: int, adversarial: int, seed: int) -> None:
    """InputError unless the sample counts and the seed are whole numbers in range."""
    for name, value, least in (("units", units, 1), ("states", states, 1),
                               ("adversarial", adversarial, 0), ("seed", seed, 0)):
        if not isinstance(value, int) or isinstance(value, bool) or value < least:
            raise InputError(name, f"a whole number >= {least}", value)
    if seed >= 2**63:
        raise InputError("seed", "a whole number below 2^63", seed)
    if units * states + adversarial > MAX_SAMPLES:
        raise InputError("units", f"units × states + adversarial at most {MAX_SAMPLES:.0e} "
                                  "samples per bound grade", f"{units * states + adversarial}")


def chunks(allocated: Allocated, units: int = DEFAULT_UNITS, states: int = DEFAULT_STATES,
           adversarial: int = DEFAULT_ADVERSARIAL, seed: int = DEFAULT_SEED,
           chunk: int = CHUNK_SAMPLES) -> list[Chunk]:
    """The tasks of a simulation, each seeded from ``seed`` by its place (SeedSequence), so
    the result is the same whichever executor runs them, in whichever order. Random units
    meet the motion states in blocks of at most ``chunk`` states, so that no task grows with
    ``states`` or ``units``."""
    check_sampling(units, states, adversarial, seed)
    motion_seed, random_seed, adversarial_seed = np.random.SeedSequence(seed).spawn(3)
    per_block = min(states, chunk)
    blocks = [StateBlock(motion_seed if index == 0 else _derived(motion_seed, index),
                         min(per_block, states - start), index)
              for index, start in enumerate(range(0, states, per_block))]
    per_chunk = max(1, chunk // per_block)
    unit_counts = [min(per_chunk, units - start) for start in range(0, units, per_chunk)]
    adversarial_counts = [min(chunk, adversarial - start)
                          for start in range(0, adversarial, chunk)]
    tasks = [Chunk(allocated, "random", count, child, block)
             for count, child in zip(unit_counts, random_seed.spawn(len(unit_counts)))
             for block in blocks]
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
    found: dict[str, tuple[list, list]] = {}
    for task, (errors, omega) in zip(tasks, (executor.map if executor else map)(run_chunk, tasks)):
        found.setdefault(task.draws, ([], []))
        found[task.draws][0].append(errors)
        found[task.draws][1].append(omega)
    return {draws: (np.vstack(err), np.vstack(om)) for draws, (err, om) in found.items()}


def _envelope_of(designs: Designs):
    """The (scalar) motion envelope of a single design point."""
    return MotionEnvelope(float(designs.specific_force[0]), float(designs.omega_max[0]),
                          float(designs.angular_accel[0]))
