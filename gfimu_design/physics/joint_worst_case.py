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
             + 2(ε² + s·ε)·|a| + (2ε·η + s·η + c·η)·‖K‖                          (remainder)

(t_λ = ∂e/∂λ, sin λ·t_μ = ∂e/∂μ; the remainder because ``|e* − e − ∂e·δ| ≤ 2ε²``, ``|e* − e| ≤
2ε`` and ``‖K‖ ≤ |ω̇| + ω²``). The first line is attained to first order by every error at
a corner of its box (:mod:`gfimu_design.physics.witness`). So ``|δ(ω_j²)| ≤ D = Σ_i |g_i|·(…)``,
a sum of tolerances times state-dependent gains (:func:`state_gains`), and the rate error
is at most (the square root handled exactly, :func:`rate_error_bound`)::

    E = max(|ω_j| − sqrt(max(ω_j² − D, 0)),  sqrt(ω_j² + D) − |ω_j|)

**Over the envelope** :func:`search` maximises E by branch-and-bound over the state space,
parametrised as a box: per component j, ``ω = Ω·(cos θ·e_j + s·sin θ·(cos φ·e_k + sin φ·e_l))``
with ``Ω cos θ ≥ ω*``, s ∈ [0, 1], φ ∈ [0, 2π) (every rate with ω_j ≥ ω*, |ω| ≤ Ω; ω and −ω
read alike), and W0, ω̇ on their spheres (D is convex in each, so the sphere holds the
maximum) through the faces of a cube, ``W0 = F·u/|u|``. Over a box, a(x) and k_e(x) are
their linear Taylor model plus a remainder bounded from the second derivatives of the
parametrisation (:func:`_remainders`); the first-order part of D is convex in the model,
so its maximum over the box is at a vertex. That gives a rigorous upper bound per box that
closes quadratically as boxes shrink; boxes that cannot beat the best state found are
pruned. The result reports both ends: the best state (its E, a per-state bound) and the
certified upper bound over all states.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .array import AccelerometerArray
from .envelope import MotionEnvelope
from .estimator import SQUARES, LeastSquaresEstimator
from .witness import tangents

GAIN_NAMES = ("bias", "scale_factor", "cross_axis", "noise_density", "misalignment", "position")
"""The tolerances whose gains :func:`state_gains` returns, in this order (= TOLERANCES)."""
PRODUCTS = (("misalignment", "misalignment"), ("scale_factor", "misalignment"),
            ("misalignment", "position"), ("scale_factor", "position"),
            ("cross_axis", "position"))
"""The second-order (remainder) terms: pairs of tolerances whose product has a gain."""
DIRECTION_CURVATURE = 2.0 / math.sqrt(3.0)  # ‖D²(u/|u|)‖ for |u| ≥ 1 (a cube face)
RTOL = 3e-3
MAX_NODES = 400_000
PHI_PIECES = 8
LOCAL_DRAWS = 64  # random points per initial box
LOCAL_STARTS = 48
LOCAL_ROUNDS = 40
SEARCH_SEED = 20261214


@dataclass(frozen=True)
class JointModel:
    """What the joint worst case needs of a design point: the array at its size, the
    estimator's gains |g| of each ω_j² (3, n), the axis tangents, envelope and noise gain."""

    array: AccelerometerArray
    weights: np.ndarray
    envelope: MotionEnvelope
    omega_min: float
    noise_gain_rthz: float
    t_lam: np.ndarray
    t_mu: np.ndarray
    sin_lam: np.ndarray

    @classmethod
    def of(cls, array, envelope, omega_min, noise_gain_rthz) -> JointModel:
        """The model of ``array`` (at its size, m) in ``envelope`` for rates from ω*."""
        rows = LeastSquaresEstimator.for_array(array).rows[SQUARES]
        return cls(array, np.abs(rows), envelope, float(omega_min), float(noise_gain_rthz),
                   *tangents(array.axes))

    def force_bound(self) -> np.ndarray:
        """Largest |a(p_i)| over the envelope, per accelerometer (m/s²)."""
        env = self.envelope
        radius = np.linalg.norm(self.array.positions, axis=-1)
        return env.specific_force + (env.angular_accel + env.omega_max**2) * radius

    def stiffness_bound(self) -> float:
        """Largest ‖K‖ = |ω̇| + ω² over the envelope (1/s²)."""
        return self.envelope.angular_accel + self.envelope.omega_max**2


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
    """Gains (..., 5) of the PRODUCTS: 2Σ|g||a| for ε², s·ε; 2Σ|g|‖K‖, Σ|g|‖K‖ (×2) for
    ε·η, s·η, c·η."""
    wa = np.sum(weights * force_norm, -1)
    wk = np.sum(weights, -1) * stiffness
    return np.stack([2.0 * wa, 2.0 * wa, 2.0 * wk, wk, wk], -1)


def forces(array: AccelerometerArray, specific_force, omega, angular_accel):
    """a(p_i) and k_e = [ω, [ω, e_i]] − [ω̇, e_i] of N states, (N, n, 3) each."""
    p, e = array.positions, array.axes
    w, wdot = omega[:, None, :], angular_accel[:, None, :]
    force = specific_force[:, None, :] + np.cross(wdot, p) + np.cross(w, np.cross(w, p))
    turn = np.cross(w, np.cross(w, e)) - np.cross(wdot, e)
    return force, turn


def state_gains(model: JointModel, specific_force, omega, angular_accel, component):
    """The gains (N, 6) and product gains (N, 5) of D at N states for rate ``component``
    (N,): ``D = gains·t + products·(t_a·t_b)`` (module docstring)."""
    force, turn = forces(model.array, *(np.atleast_2d(x) for x in
                                        (specific_force, omega, angular_accel)))
    weights = model.weights[np.asarray(component)]
    stiffness = (np.linalg.norm(np.atleast_2d(angular_accel), axis=-1)
                 + np.sum(np.atleast_2d(omega) ** 2, -1))
    return (_first_order(model, force, turn, weights),
            _second_order(weights, np.linalg.norm(force, axis=-1), stiffness))


def tolerance_vector(tolerances: dict) -> np.ndarray:
    """The tolerances (SI, by GAIN_NAMES) as the vector the gains multiply."""
    return np.array([tolerances[name] for name in GAIN_NAMES], dtype=float)


def product_vector(t: np.ndarray) -> np.ndarray:
    """The products t_a·t_b of PRODUCTS from a tolerance vector."""
    index = {name: j for j, name in enumerate(GAIN_NAMES)}
    return np.array([t[index[a]] * t[index[b]] for a, b in PRODUCTS])


def rate_error_bound(error_sq, omega_lo, omega_hi=None):
    """The largest rate error for an error of at most ``error_sq`` in ω_j² and |ω_j| in
    ``[omega_lo, omega_hi]`` (a single rate when ``omega_hi`` is None): the estimate
    sqrt(max(ω² ∓ D, 0)) at its worst, the square root taken exactly."""
    omega_hi = omega_lo if omega_hi is None else omega_hi
    error_sq = np.maximum(error_sq, 0.0)
    peak = np.clip(np.sqrt(error_sq), omega_lo, omega_hi)  # ω − sqrt(ω² − D) rises to sqrt(D)
    lowered = peak - np.sqrt(np.maximum(peak**2 - error_sq, 0.0))
    raised = np.sqrt(omega_lo**2 + error_sq) - omega_lo
    return np.maximum(lowered, raised)


# -- the state space as boxes -------------------------------------------------------------------

@dataclass
class Boxes:
    """N boxes of the state space: per box the rate component, the cube faces of W0 and ω̇
    (−1 where that part of the envelope is zero), and bounds (N, 7) on (θ, s, φ, u_W, u_α)."""

    component: np.ndarray
    face_force: np.ndarray
    face_accel: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def __len__(self):
        return len(self.component)

    def take(self, index) -> Boxes:
        """The boxes at ``index``."""
        return Boxes(self.component[index], self.face_force[index], self.face_accel[index],
                     self.lower[index], self.upper[index])


def _initial_boxes(model: JointModel) -> Boxes:
    env = model.envelope
    theta_max = math.acos(min(1.0, model.omega_min / env.omega_max))
    force_faces = range(6) if env.specific_force > 0 else [-1]
    accel_faces = range(6) if env.angular_accel > 0 else [-1]
    cells = list(itertools.product(range(3), force_faces, accel_faces, range(PHI_PIECES)))
    component, face_force, face_accel, piece = (np.array(c) for c in zip(*cells))
    lower = np.zeros((len(cells), 7))
    upper = np.zeros((len(cells), 7))
    upper[:, 0], upper[:, 1] = theta_max, 1.0
    lower[:, 2] = 2 * math.pi * piece / PHI_PIECES
    upper[:, 2] = 2 * math.pi * (piece + 1) / PHI_PIECES
    for column, faces in ((3, face_force), (5, face_accel)):
        lower[:, column:column + 2] = np.where(faces[:, None] >= 0, -1.0, 0.0)
        upper[:, column:column + 2] = np.where(faces[:, None] >= 0, 1.0, 0.0)
    return Boxes(component, face_force, face_accel, lower, upper)


def _frames(component):
    """e_j, e_k, e_l (N, 3) each for rate component j."""
    eye = np.eye(3)
    return eye[component], eye[(component + 1) % 3], eye[(component + 2) % 3]


def _on_sphere(face, u):
    """Points ``d = c/|c|`` (N, 3) of cube faces (c = ±e_f + u1·e_f+1 + u2·e_f+2) and their
    derivatives (N, 3, 2) in u; zeros where face is −1."""
    axis, sign = face % 3, np.where(face < 3, 1.0, -1.0)
    eye = np.eye(3)
    base = sign[:, None] * eye[axis]
    tangents = np.stack([eye[(axis + 1) % 3], eye[(axis + 2) % 3]], -1)  # (N, 3, 2)
    cube = base + np.einsum("nij,nj->ni", tangents, u)
    norm = np.linalg.norm(cube, axis=-1, keepdims=True)
    d = cube / norm
    derivative = (tangents - d[:, :, None] * np.einsum("ni,nij->nj", d, tangents)[:, None, :]
                  ) / norm[:, :, None]
    active = (face >= 0)[:, None]
    return d * active, derivative * active[:, :, None]


def box_states(model: JointModel, boxes: Boxes, x: np.ndarray):
    """The states at parameters ``x`` (N, 7) of ``boxes``: W0, ω, ω̇ (N, 3) each, and their
    derivatives (N, 3, 7) in the parameters."""
    env = model.envelope
    ej, ek, el = _frames(boxes.component)
    theta, s, phi = x[:, 0:1], x[:, 1:2], x[:, 2:3]
    across = np.cos(phi) * ek + np.sin(phi) * el
    turn = -np.sin(phi) * ek + np.cos(phi) * el
    omega = env.omega_max * (np.cos(theta) * ej + s * np.sin(theta) * across)
    d_omega = np.zeros(x.shape[:1] + (3, 7))
    d_omega[:, :, 0] = env.omega_max * (-np.sin(theta) * ej + s * np.cos(theta) * across)
    d_omega[:, :, 1] = env.omega_max * np.sin(theta) * across
    d_omega[:, :, 2] = env.omega_max * s * np.sin(theta) * turn
    d_force, d_accel = np.zeros_like(d_omega), np.zeros_like(d_omega)
    force, jacobian = _on_sphere(boxes.face_force, x[:, 3:5])
    d_force[:, :, 3:5] = env.specific_force * jacobian
    accel, jacobian = _on_sphere(boxes.face_accel, x[:, 5:7])
    d_accel[:, :, 5:7] = env.angular_accel * jacobian
    return (env.specific_force * force, omega, env.angular_accel * accel,
            d_force, d_omega, d_accel)


def _models(model: JointModel, boxes: Boxes, center):
    """a(p_i), k_e at the box centres (N, n, 3) and their Jacobians (N, n, 3, 7)."""
    w0, omega, alpha, d_w0, d_omega, d_alpha = box_states(model, boxes, center)
    force, turn = forces(model.array, w0, omega, alpha)
    p, e = model.array.positions, model.array.axes
    w = omega[:, None, :, None]  # (N, 1, 3, 1)
    dw = d_omega[:, None, :, :]  # (N, 1, 3, 7)

    def centripetal(r):  # D[ω×(ω×r)]·dω = dω×(ω×r) + ω×(dω×r), (N, n, 3, 7)
        r = r[None, :, :, None]
        return (np.cross(dw, np.cross(w, r, axis=2), axis=2)
                + np.cross(w, np.cross(dw, r, axis=2), axis=2))

    d_force = (d_w0[:, None] + np.cross(d_alpha[:, None], p[None, :, :, None], axis=2)
               + centripetal(p))
    d_turn = centripetal(e) - np.cross(d_alpha[:, None], e[None, :, :, None], axis=2)
    return force, turn, d_force, d_turn


def _remainders(model: JointModel, half):
    """Bounds (N, n) on |a − model| and |k_e − model| over boxes of half-widths h (N, 7).

    From the rate, ``½|D²(ω×(ω×r))| ≤ (|ω'|² + Ω|ω''|)·|r|`` along any step of the box, with
    ``|ω'|² ≤ Ω²(2h_θ² + h_s² + h_φ²)`` and ``|ω''| ≤ Ω·sqrt(h_θ⁴ + (h_θ² + 2h_θh_s + h_φ²)² +
    4(h_θh_φ + h_sh_φ)²)`` (the partials of ω/Ω are sines and cosines); from the directions
    of W0 and ω̇, ``½·(2/√3)·|h_u|²`` times F (or α·|p|)."""
    env = model.envelope
    radius = np.linalg.norm(model.array.positions, axis=-1)
    h_theta, h_s, h_phi = half[:, 0], half[:, 1], half[:, 2]
    first = 2 * h_theta**2 + h_s**2 + h_phi**2
    second = np.sqrt(h_theta**4 + (h_theta**2 + 2 * h_theta * h_s + h_phi**2) ** 2
                     + 4 * (h_theta * h_phi + h_s * h_phi) ** 2)
    rate = env.omega_max**2 * (first + second)
    force = 0.5 * DIRECTION_CURVATURE * np.sum(half[:, 3:5] ** 2, -1)
    accel = 0.5 * DIRECTION_CURVATURE * np.sum(half[:, 5:7] ** 2, -1)
    on_force = (rate[:, None] * radius + env.specific_force * force[:, None]
                + env.angular_accel * accel[:, None] * radius)
    on_turn = rate[:, None] + env.angular_accel * accel[:, None] * np.ones_like(radius)
    return on_force, on_turn


VERTICES = np.array(list(itertools.product((-1.0, 1.0), repeat=7)))


def _box_bounds(model: JointModel, boxes: Boxes, t: np.ndarray, constant: np.ndarray):
    """Rigorous upper bounds on D over each box (N,), and how much each side of each box
    moves the bound (N, 7), to choose where to split."""
    center = 0.5 * (boxes.lower + boxes.upper)
    half = 0.5 * (boxes.upper - boxes.lower)
    force, turn, d_force, d_turn = _models(model, boxes, center)
    active = np.flatnonzero(np.any(half > 0, axis=0))
    vertices = np.unique(VERTICES[:, active], axis=0)
    step = vertices[None, :, :] * half[:, None, active]  # (N, V, d)
    force_v = force[:, None] + np.einsum("nijk,nvk->nvij", d_force[..., active], step)
    turn_v = turn[:, None] + np.einsum("nijk,nvk->nvij", d_turn[..., active], step)
    w = model.weights[boxes.component]
    first = np.max(_first_order(model, force_v, turn_v, w[:, None, :]) @ t, axis=1)
    on_force, on_turn = _remainders(model, half)
    per_force = w * (t[1] + t[2] + t[4] * (1.0 + model.sin_lam))  # (N, n)
    slack = np.sum(per_force * on_force + w * t[5] * on_turn, -1)
    moves = (np.einsum("ni,nik->nk", per_force, np.linalg.norm(d_force, axis=2))
             + np.einsum("ni,nik->nk", w * t[5], np.linalg.norm(d_turn, axis=2))) * half
    moves[:, :3] += slack[:, None] * half[:, :3] / np.maximum(
        np.sum(half[:, :3], -1, keepdims=True), 1e-300)
    return first + slack + constant[boxes.component], moves


@dataclass(frozen=True)
class WorstState:
    """The result of :func:`search`: the best state found (its rate error bound ``value``,
    rad/s), the certified upper bound over every state (``upper``), the nodes evaluated,
    and whether the search stopped early on a state above ``stop_above``."""

    specific_force: np.ndarray
    omega: np.ndarray
    angular_accel: np.ndarray
    component: int
    value: float
    upper: float
    nodes: int
    stopped_early: bool = False

    @property
    def state(self) -> tuple:
        """(specific force, ω, ω̇) of the best state, (3,) each."""
        return self.specific_force, self.omega, self.angular_accel


def constant_terms(model: JointModel, t: np.ndarray) -> np.ndarray:
    """The state-free part of the box bound per component (3,): the product terms at the
    envelope's largest |a(p_i)| and ‖K‖."""
    products = _second_order(model.weights, model.force_bound(), model.stiffness_bound())
    return products @ product_vector(t)


def _values(model: JointModel, boxes: Boxes, x, t, products):
    """E at parameters ``x`` (N, 7) of ``boxes`` (legal states: a per-state bound), and the
    states."""
    w0, omega, alpha, *_ = box_states(model, boxes, x)
    gains, product_gains = state_gains(model, w0, omega, alpha, boxes.component)
    omega_j = np.abs(omega[np.arange(len(boxes)), boxes.component])
    return rate_error_bound(gains @ t + product_gains @ products, omega_j), (w0, omega, alpha)


def _local_best(model: JointModel, boxes: Boxes, t, products, rng):
    """A good state to start the pruning from: random points of the state space, the best
    refined by shrinking random steps (kept within their boxes). Returns (E, parameters,
    index of its box)."""
    draws = np.repeat(np.arange(len(boxes)), LOCAL_DRAWS)
    cells = boxes.take(draws)
    x = cells.lower + rng.uniform(size=cells.lower.shape) * (cells.upper - cells.lower)
    values, _ = _values(model, cells, x, t, products)
    top = np.argsort(values)[-LOCAL_STARTS:]
    cells, x, values = cells.take(top), x[top], values[top]
    span = _initial_span(model)
    for step in np.geomspace(0.2, 1e-5, LOCAL_ROUNDS):
        trial = np.clip(x + step * span * rng.normal(size=x.shape), cells.lower, cells.upper)
        trial_values, _ = _values(model, cells, trial, t, products)
        better = trial_values > values
        x[better], values[better] = trial[better], trial_values[better]
    best = int(np.argmax(values))
    return float(values[best]), cells.take([best]), x[best:best + 1]


def _initial_span(model: JointModel) -> np.ndarray:
    """The width of each parameter's full range (θ, s, φ, u_W, u_α)."""
    theta_max = math.acos(min(1.0, model.omega_min / model.envelope.omega_max))
    return np.array([theta_max, 1.0, 2 * math.pi, 2.0, 2.0, 2.0, 2.0])


def search(model: JointModel, t: np.ndarray, rtol: float = RTOL, stop_above: float | None = None,
           certify_at: float = 0.0, max_nodes: int = MAX_NODES,
           seed: int = SEARCH_SEED) -> WorstState:
    """Branch-and-bound for the largest rate error bound E over the envelope, tolerances
    ``t`` (by GAIN_NAMES). Starts from a local search's best state; prunes every box whose
    bound is at most ``certify_at`` or within ``rtol`` (relative) of the best state; stops
    when none is left, or, given ``stop_above``, as soon as a state exceeds it, or after
    ``max_nodes`` boxes (``upper`` is then the bound over the boxes left, still
    rigorous)."""
    boxes = _initial_boxes(model)
    constant = constant_terms(model, t)
    products = product_vector(t)
    omega_max = model.envelope.omega_max
    best, cell, x = _local_best(model, boxes, t, products, np.random.default_rng(seed))
    best_at = (cell, x)
    pruned_upper, nodes = 0.0, 0
    stopped = stop_above is not None and best > stop_above
    while len(boxes) and not stopped:
        nodes += len(boxes)
        center = 0.5 * (boxes.lower + boxes.upper)
        values, _ = _values(model, boxes, center, t, products)
        top = int(np.argmax(values))
        if values[top] > best:
            best, best_at = float(values[top]), (boxes.take([top]), center[top:top + 1])
        bound, moves = _box_bounds(model, boxes, t, constant)
        upper = rate_error_bound(bound, omega_max * np.cos(boxes.upper[:, 0]),
                                 omega_max * np.cos(boxes.lower[:, 0]))
        stopped = stop_above is not None and best > stop_above
        keep = upper > max(best * (1.0 + rtol), certify_at)
        if stopped or nodes >= max_nodes:
            pruned_upper = max(pruned_upper, float(upper.max()))
            break
        if np.any(~keep):
            pruned_upper = max(pruned_upper, float(upper[~keep].max()))
        kept = np.flatnonzero(keep)
        boxes = _split(boxes.take(kept), moves[kept])
    cell, x = best_at
    _, (w0, omega, alpha) = _values(model, cell, x, t, products)
    return WorstState(w0[0], omega[0], alpha[0], int(cell.component[0]), best,
                      max(pruned_upper, best) if not stopped or nodes else np.inf, nodes,
                      stopped)


def _split(boxes: Boxes, moves: np.ndarray) -> Boxes:
    """Each box halved across the side that moves its bound most."""
    widest = np.argmax(moves, axis=1)
    rows = np.arange(len(boxes))
    middle = 0.5 * (boxes.lower[rows, widest] + boxes.upper[rows, widest])
    low, high = boxes.upper.copy(), boxes.lower.copy()
    low[rows, widest], high[rows, widest] = middle, middle
    both = np.concatenate
    return Boxes(both([boxes.component] * 2), both([boxes.face_force] * 2),
                 both([boxes.face_accel] * 2), both([boxes.lower, high]),
                 both([low, boxes.upper]))
