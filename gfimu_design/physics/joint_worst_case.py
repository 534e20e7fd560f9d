"""The joint worst case: the largest rate error of the estimator over every motion state of
the envelope and every error pattern inside the tolerance box, at once, in the exact model.

**At one motion state** (W0, ω, ω̇) the estimate of ω_j² is ``Σ_i g_i A_i`` (g the estimator's
row of ω_j², exact for exact readings), so it moves by ``Σ_i g_i δA_i``, and each
accelerometer's errors are its own: the worst pattern is chosen accelerometer by
accelerometer. With ``a = a(p_i)`` the specific force (1) at the nominal position, ``K =
[ω̇]× + ωωᵀ − ω²I`` (``a(p + δp) = a + K·δp`` exactly: a is affine in p) and ``k_e = Kᵀe =
[ω, [ω, e]] − [ω̇, e]``, the exact change of reading i (scale factor s, cross-axis vector c ⊥
e*, bias b, noise n, position error δp, axis e* tilted from e by at most ε in any direction)
obeys::

    |δA_i| ≤ b + kσ + s·|a·e| + (c + ε)·|a⊥| + η·|k_e|                     (first order)
             + (ε²/2 + s·ε + c·ε)·(|a·e| + |a⊥|) + (ε·η + s·η + c·η)·‖K‖     (remainder)

(a⊥ the part of a orthogonal to e; ‖K‖ ≤ |ω̇| + ω²; the remainder from the bounds on the
sensing vector of :mod:`gfimu_design.physics.reading_change`, with |a·e| + |a⊥| ≤ √2·|a|).
The first line is attained to first order by every error at a corner of its box, the tilt
and the cross-axis vector along ±a⊥ (:mod:`gfimu_design.physics.witness`). So ``|δ(ω_j²)| ≤ D
= Σ_i |g_i|·(…)``, a posynomial in the tolerances with state-dependent gains
(:func:`state_gains`): the exchange's GP.

The bound the search certifies is tighter where it matters: the second-order terms keep
their sign. Per direction of the change, lowering or raising the estimate of ω_j², every
reading moves against or along its gain g_i as far as
:mod:`gfimu_design.physics.reading_change` allows (exact to second order), giving D_− and D_+
(:func:`state_bounds`), and the rate error is at most (the square root handled exactly,
:func:`rate_error_bound`)::

    E = max(|ω_j| − sqrt(max(ω_j² − D_−, 0)),  sqrt(ω_j² + D_+) − |ω_j|)

The search of the envelope for the largest E, certified by branch-and-bound, is
:mod:`gfimu_design.physics.worst_state_search`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .array import AccelerometerArray, axis_frame
from .envelope import MotionEnvelope
from .estimator import SQUARES, LeastSquaresEstimator
from .reading_change import ROOT_2, change_bounds
from .readings import Motion, force_gradient, specific_force_at

GAIN_NAMES = ("bias", "scale_factor", "cross_axis", "noise_density", "misalignment", "position")
"""The tolerances whose gains :func:`state_gains` returns, in this order (= TOLERANCES)."""
TOLERANCE_PRODUCTS = (("misalignment", "misalignment"), ("scale_factor", "misalignment"),
                      ("cross_axis", "misalignment"), ("misalignment", "position"),
                      ("scale_factor", "position"), ("cross_axis", "position"))
"""The second-order (remainder) terms: pairs of tolerances whose product has a gain."""

@dataclass(frozen=True)
class JointModel:
    """What the joint worst case needs of a design point: the array at its size, the
    estimator's gains of each ω_j² (3, n) as |g| and sign (±1), envelope and noise gain, and
    two unit vectors u, w completing each axis's orthonormal frame (:func:`axis_frame`)."""

    array: AccelerometerArray
    weights: np.ndarray
    signs: np.ndarray
    envelope: MotionEnvelope
    omega_min: float
    noise_gain_rthz: float
    u: np.ndarray
    w: np.ndarray

    @functools.cached_property
    def frame(self) -> np.ndarray:
        """Each accelerometer's orthonormal frame (n, 3, 3): rows e, u, w."""
        return np.stack([self.array.axes, self.u, self.w], 1)

    @functools.cached_property
    def frame_p(self) -> np.ndarray:
        """p_i·f for each frame vector f (n, 3)."""
        return np.einsum("ic,ifc->if", self.array.positions, self.frame)

    @functools.cached_property
    def linear_maps(self) -> tuple:
        """The matrices (3n, 3), (3n, 3), (9n, 3) that give the parts of a(p_i) on each
        frame from W0 (the frame itself) and from ω̇ (``f·[ω̇, p] = ω̇·(p × f)``), and of k_f
        from ω̇ (``−[ω̇, f] = f × ω̇``, the matrix of f × ·)."""
        f = self.frame
        moment = np.cross(self.array.positions[:, None, :], f)
        zero = np.zeros(f.shape[:2])
        skew = np.stack([np.stack([zero, -f[..., 2], f[..., 1]], -1),
                         np.stack([f[..., 2], zero, -f[..., 0]], -1),
                         np.stack([-f[..., 1], f[..., 0], zero], -1)], 2)
        return f.reshape(-1, 3), moment.reshape(-1, 3), skew.reshape(-1, 3)

    @classmethod
    def of(cls, array, envelope, omega_min, noise_gain_rthz) -> JointModel:
        """The model of ``array`` (at its size, m) in ``envelope`` for rates from ω*."""
        rows = LeastSquaresEstimator.for_array(array).rows[SQUARES]
        return cls(array, np.abs(rows), np.where(rows >= 0, 1.0, -1.0), envelope,
                   float(omega_min), float(noise_gain_rthz), *axis_frame(array.axes))


def sized_estimator(array) -> LeastSquaresEstimator:
    """The estimator of a design's ``array`` at its size, or InputError naming the lever arm
    where it no longer observes the rate: the centripetal columns of the design matrix scale
    with the array's size v and the specific force's do not, so at a small enough v (below
    about 1e-9 m for the built-in layouts) the pseudo-inverse's rank cut (RANK_RTOL) drops
    the rate's columns, and a bound built on its gains (zero) would certify anything (a lever
    arm of 1e-12 m was certified at 0 rad/s)."""
    estimator = LeastSquaresEstimator.for_array(array)
    if not estimator.observes_rate:
        size = float(np.max(np.linalg.norm(array.positions, axis=-1)))
        raise InputError("lever_arm", "a lever arm at which the estimator still resolves the "
                                      "rate (the centripetal terms shrink with the array's "
                                      "size, the specific force's do not: at this size the "
                                      "least-squares estimator drops them)", f"{size:g} m")
    return estimator


def _first_order(model: JointModel, force, turn, weights) -> np.ndarray:
    """Gains (..., 6) of the first-order terms from a(p_i) (..., n, 3), k_e (..., n, 3) and
    the weights |g_i| (..., n): Σ_i |g_i|·(1, |a·e|, |a⊥|, k√B, |a⊥|, |k_e|) — a tilt of ε
    in any direction moves the reading as far as a cross-axis error of ε does."""
    e = model.array.axes
    along = np.sum(force * e, -1)
    across = np.sqrt(np.maximum(np.sum(force * force, -1) - along**2, 0.0))
    total = np.broadcast_to(np.sum(weights, -1), along.shape[:-1])
    tilted = np.sum(weights * across, -1)
    return np.stack([total, np.sum(weights * np.abs(along), -1), tilted,
                     model.noise_gain_rthz * total, tilted,
                     np.sum(weights * np.linalg.norm(turn, axis=-1), -1)], -1)


def _second_order(weights, force_norm, stiffness) -> np.ndarray:
    """Gains (..., 6) of the TOLERANCE_PRODUCTS (module docstring): Σ|g||a|/√2 for ε²,
    √2·Σ|g||a| for s·ε and c·ε (|a·e| + |a⊥| ≤ √2|a|); Σ|g|‖K‖ for ε·η, s·η, c·η."""
    wa = np.sum(weights * force_norm, -1)
    wk = np.sum(weights, -1) * stiffness
    return np.stack([wa / ROOT_2, ROOT_2 * wa, ROOT_2 * wa, wk, wk, wk], -1)


def state_gains(model: JointModel, specific_force, omega, angular_accel, component):
    """The gains (N, 6) and product gains (N, 6) of D at N states for rate ``component``
    (N,): ``D = gains·t + products·(t_a·t_b)`` (module docstring)."""
    motion = Motion(specific_force, omega, angular_accel)
    force = specific_force_at(motion, model.array.positions)
    turn = force_gradient(motion, model.array.axes)
    weights = model.weights[np.asarray(component)]
    stiffness = (np.linalg.norm(np.atleast_2d(angular_accel), axis=-1)
                 + np.sum(np.atleast_2d(omega) ** 2, -1))
    return (_first_order(model, force, turn, weights),
            _second_order(weights, np.linalg.norm(force, axis=-1), stiffness))


def tolerance_vector(tolerances: dict) -> np.ndarray:
    """The tolerances (SI, by GAIN_NAMES) as the vector the gains multiply."""
    return np.array([tolerances[name] for name in GAIN_NAMES], dtype=float)


def product_vector(t: np.ndarray) -> np.ndarray:
    """The products t_a·t_b of TOLERANCE_PRODUCTS from a tolerance vector."""
    index = {name: j for j, name in enumerate(GAIN_NAMES)}
    return np.array([t[index[a]] * t[index[b]] for a, b in TOLERANCE_PRODUCTS])


def state_parts(model: JointModel, specific_force, omega, angular_accel):
    """The parts of :func:`change_bounds` at N states: a(p_i) on each accelerometer's frame
    (3, N, n), k_f = Kᵀf of each frame vector f (9, N, n), and ‖K‖ ≤ |ω̇| + ω² (N,). From
    ``f·a = f·W0 + ω̇·(p × f) + (ω·p)(ω·f) − ω²(p·f)`` and ``k_f = (ω·f)ω − ω²f + f × ω̇``."""
    frame = model.frame
    on_frame = np.einsum("nc,ifc->nif", omega, frame)
    squared = np.sum(omega**2, -1)
    force = (force_linear(model, specific_force, angular_accel)
             + (omega @ model.array.positions.T)[..., None] * on_frame
             - squared[:, None, None] * model.frame_p)
    turns = on_frame[..., None] * omega[:, None, None, :] - squared[:, None, None, None] * frame
    turns = turns.reshape(turns.shape[:2] + (9,)) + turn_linear(model, angular_accel)
    stiffness = np.linalg.norm(angular_accel, axis=-1) + squared
    return np.moveaxis(force, -1, 0), np.moveaxis(turns, -1, 0), stiffness


def state_bounds(model: JointModel, specific_force, omega, angular_accel, component, t):
    """Bounds (lowering, raising) (N,) on how far errors inside the tolerances ``t`` (by
    GAIN_NAMES) can move the estimate of ω_j² (j = ``component``, (N,)) down and up at N
    states (W0, ω, ω̇; (N, 3) each): every accelerometer's reading moved against or along
    its estimator gain, as far as :func:`change_bounds` allows, plus bias and noise."""
    states = (np.atleast_2d(x) for x in (specific_force, omega, angular_accel))
    force, turns, stiffness = state_parts(model, *states)
    component = np.broadcast_to(component, stiffness.shape)
    w, sign = model.weights[component], model.signs[component]
    moves = change_bounds(force, turns, stiffness[:, None], sign, t)
    free = (t[0] + t[3] * model.noise_gain_rthz) * np.sum(w, -1)
    return tuple(np.sum(w * move, -1) + free for move in moves)


def rate_error_bound(lowering, omega_lo, omega_hi=None, raising=None):
    """The largest rate error for a lowering of at most ``lowering`` and a raising of at most
    ``raising`` (default: the same) in the estimate of ω_j², with |ω_j| in ``[omega_lo,
    omega_hi]`` (a single rate when ``omega_hi`` is None): the estimate sqrt(max(ω² − D, 0))
    or sqrt(ω² + D) at its worst, the square root taken exactly."""
    omega_hi = omega_lo if omega_hi is None else omega_hi
    lowering = np.maximum(lowering, 0.0)
    raising = lowering if raising is None else np.maximum(raising, 0.0)
    peak = np.clip(np.sqrt(lowering), omega_lo, omega_hi)  # ω − sqrt(ω² − D) rises to sqrt(D)
    lowered = peak - np.sqrt(np.maximum(peak**2 - lowering, 0.0))
    raised = np.sqrt(omega_lo**2 + raising) - omega_lo
    return np.maximum(lowered, raised)


def force_linear(model: JointModel, specific_force, angular_accel):
    """The part of a(p_i) on each frame (…, n, 3) that W0 and ω̇ (…, 3) give: frame·W0 +
    ω̇·(p × frame)."""
    on_w0, on_accel, _ = model.linear_maps
    force = specific_force @ on_w0.T + angular_accel @ on_accel.T
    return force.reshape(force.shape[:-1] + (-1, 3))


def turn_linear(model: JointModel, angular_accel):
    """The part of k_e, k_u, k_w (…, n, 9) that ω̇ (…, 3) gives: f × ω̇."""
    turn = angular_accel @ model.linear_maps[2].T
    return turn.reshape(turn.shape[:-1] + (-1, 9))
