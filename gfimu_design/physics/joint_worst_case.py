"""The joint worst case: the largest rate error of the estimator over every motion state of
the envelope and every error pattern inside the tolerance box, at once, in the exact model.

**At one motion state** (W0, ω, ω̇) the estimate of ω_j² is ``Σ_i g_i A_i`` (g the estimator's
row of ω_j², exact for exact readings), so it moves by ``Σ_i g_i δA_i``, and each
accelerometer's errors are its own: the worst pattern is chosen accelerometer by
accelerometer. With ``a = a(p_i)`` the specific force (1) at the nominal position, ``K =
[ω̇]× + ωωᵀ − ω²I`` (``a(p + δp) = a + K·δp`` exactly: a is affine in p) and ``k_e = Kᵀe =
[ω, [ω, e]] − [ω̇, e]``, the exact change of reading i (scale factor s, cross-axis vector c ⊥
e, bias b, noise n, position error δp, axis e* at angles λ + δλ, μ + δμ) obeys::

    |δA_i| ≤ b + kσ + s·|a·e| + c·|a⊥| + ε·(|a·t_λ| + sin λ·|a·t_μ|) + η·|k_e|      (first order)
             + (√5/2·ε² + √2·s·ε)·|a| + (√2·ε·η + s·η + c·η)·‖K‖                 (remainder)

(t_λ = ∂e/∂λ, sin λ·t_μ = ∂e/∂μ; ‖K‖ ≤ |ω̇| + ω²). The remainder: along the path τ ↦
e(λ + τδλ, μ + τδμ), ``|e* − e| ≤ ∫|e'| ≤ √2·ε``, and ``e* − e − ∂e·δ = ∫(1 − τ)e''`` with
``e'' = −(δλ² + δμ² sin²λ)·e − δμ² sin λ cos λ·t_λ + 2δλδμ cos λ·t_μ``, whose length is at
most ε²·sqrt(4 + cos²λ) ≤ √5·ε² (each term grows with δλ², δμ²), so that remainder is at most
√5/2·ε². The first line is attained to first order by every error at a corner of its box
(:mod:`gfimu_design.physics.witness`). So ``|δ(ω_j²)| ≤ D = Σ_i |g_i|·(…)``, a posynomial in
the tolerances with state-dependent gains (:func:`state_gains`): the exchange's GP.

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

from .array import AccelerometerArray, axis_tangents
from .envelope import MotionEnvelope
from .estimator import SQUARES, LeastSquaresEstimator
from .reading_change import ROOT_2, ROOT_5, change_bounds
from .readings import Motion, force_gradient, specific_force_at

GAIN_NAMES = ("bias", "scale_factor", "cross_axis", "noise_density", "misalignment", "position")
"""The tolerances whose gains :func:`state_gains` returns, in this order (= TOLERANCES)."""
TOLERANCE_PRODUCTS = (("misalignment", "misalignment"), ("scale_factor", "misalignment"),
            ("misalignment", "position"), ("scale_factor", "position"),
            ("cross_axis", "position"))
"""The second-order (remainder) terms: pairs of tolerances whose product has a gain."""

@dataclass(frozen=True)
class JointModel:
    """What the joint worst case needs of a design point: the array at its size, the
    estimator's gains of each ω_j² (3, n) as |g| and sign (±1), the axis tangents, envelope
    and noise gain."""

    array: AccelerometerArray
    weights: np.ndarray
    signs: np.ndarray
    envelope: MotionEnvelope
    omega_min: float
    noise_gain_rthz: float
    t_lam: np.ndarray
    t_mu: np.ndarray
    sin_lam: np.ndarray

    @functools.cached_property
    def frame(self) -> np.ndarray:
        """Each accelerometer's orthonormal frame (n, 3, 3): rows e, t_λ, t_μ."""
        return np.stack([self.array.axes, self.t_lam, self.t_mu], 1)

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
                   float(omega_min), float(noise_gain_rthz), *axis_tangents(array.axes))


def _first_order(model: JointModel, force, turn, weights) -> np.ndarray:
    """Gains (..., 6) of the first-order terms from a(p_i) (..., n, 3), k_e (..., n, 3) and
    the weights |g_i| (..., n): Σ_i |g_i|·(1, |a·e|, |a⊥|, k√B, |a·t_λ| + sin λ|a·t_μ|, |k_e|)."""
    e = model.array.axes
    along = np.sum(force * e, -1)
    across = np.sqrt(np.maximum(np.sum(force * force, -1) - along**2, 0.0))
    tilt = np.abs(np.sum(force * model.t_lam, -1)) + model.sin_lam * np.abs(
        np.sum(force * model.t_mu, -1))
    total = np.broadcast_to(np.sum(weights, -1), along.shape[:-1])
    return np.stack([total, np.sum(weights * np.abs(along), -1),
                     np.sum(weights * across, -1), model.noise_gain_rthz * total,
                     np.sum(weights * tilt, -1),
                     np.sum(weights * np.linalg.norm(turn, axis=-1), -1)], -1)


def _second_order(weights, force_norm, stiffness) -> np.ndarray:
    """Gains (..., 5) of the TOLERANCE_PRODUCTS (module docstring): √5/2·Σ|g||a| for ε², √2·Σ|g||a|
    for s·ε; √2·Σ|g|‖K‖, Σ|g|‖K‖ (×2) for ε·η, s·η, c·η."""
    wa = np.sum(weights * force_norm, -1)
    wk = np.sum(weights, -1) * stiffness
    return np.stack([ROOT_5 / 2 * wa, ROOT_2 * wa, ROOT_2 * wk, wk, wk], -1)


def state_gains(model: JointModel, specific_force, omega, angular_accel, component):
    """The gains (N, 6) and product gains (N, 5) of D at N states for rate ``component``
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
    moves = change_bounds(force, turns, stiffness[:, None], model.sin_lam, sign, t)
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
    """The part of k_e, k_λ, k_μ (…, n, 9) that ω̇ (…, 3) gives: f × ω̇."""
    turn = angular_accel @ model.linear_maps[2].T
    return turn.reshape(turn.shape[:-1] + (-1, 9))
