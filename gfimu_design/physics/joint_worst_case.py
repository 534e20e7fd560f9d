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

**Over the envelope** :func:`search` maximises E by branch-and-bound over the state space,
parametrised as a box: per component j, ``ω = Ω·(cos θ·e_j + s·sin θ·(cos φ·e_k + sin φ·e_l))``
with ``Ω cos θ ≥ ω*``, s ∈ [0, 1], φ ∈ [0, 2π) (every rate with ω_j ≥ ω*, |ω| ≤ Ω; ω and −ω
read alike), and W0, ω̇ on their spheres (the exact worst change is convex in each, so the
sphere holds the maximum): first the whole sphere, then the faces of a cube, ``W0 =
F·u/|u|``, halved as needed. Over a box the rate's part of a(p_i) and of k_f = Kᵀf (f = e,
t_λ, t_μ) is its linear Taylor model plus a remainder bounded from the second derivatives
(:func:`_remainders`); W0 and ω̇ enter linearly, and their directions are held in a convex
polytope (:func:`_cone_hulls`). Each reading's exact worst change is convex in these parts,
so its maximum over the box is at a vertex (rate steps × the two polytopes' vertices), where
:func:`change_bounds` bounds it; D_+ is bounded by D_− plus what raising can add over
lowering (:func:`asymmetry`). That gives a rigorous upper bound per box that
closes quadratically as boxes shrink; boxes that cannot beat the best state found are
pruned, and each box kept is halved across the side that moves its bound most (measured at
the vertices, :func:`_moves`). The result reports both ends: the best state (its E, a
per-state bound) and the certified upper bound over all states.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np

from .array import AccelerometerArray
from .envelope import MotionEnvelope
from .estimator import SQUARES, LeastSquaresEstimator
from .reading_change import ROOT_2, ROOT_5, asymmetry, change_bounds, reach
from .witness import tangents

GAIN_NAMES = ("bias", "scale_factor", "cross_axis", "noise_density", "misalignment", "position")
"""The tolerances whose gains :func:`state_gains` returns, in this order (= TOLERANCES)."""
TOLERANCE_PRODUCTS = (("misalignment", "misalignment"), ("scale_factor", "misalignment"),
            ("misalignment", "position"), ("scale_factor", "position"),
            ("cross_axis", "position"))
"""The second-order (remainder) terms: pairs of tolerances whose product has a gain."""
RTOL = 3e-3
MAX_NODES = 400_000
PHI_PIECES = 8
LOCAL_DRAWS = 64  # random points per initial box
LOCAL_STARTS = 48
LOCAL_ROUNDS = 40
JOINT_SEARCH_SEED = 20261214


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
                   float(omega_min), float(noise_gain_rthz), *tangents(array.axes))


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
    force = (_force_linear(model, specific_force, angular_accel)
             + (omega @ model.array.positions.T)[..., None] * on_frame
             - squared[:, None, None] * model.frame_p)
    turns = on_frame[..., None] * omega[:, None, None, :] - squared[:, None, None, None] * frame
    turns = turns.reshape(turns.shape[:2] + (9,)) + _turn_linear(model, angular_accel)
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


# -- the state space as boxes -------------------------------------------------------------------

@dataclass
class Boxes:
    """N boxes of the state space: per box the rate component, the cube faces of W0 and ω̇
    (SPHERE for all directions, −1 where that part of the envelope is zero), and bounds (N,
    7) on (θ, s, φ, u_W, u_α)."""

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

    def join(self, other: Boxes) -> Boxes:
        """These boxes and ``other``'s."""
        return Boxes(*(np.concatenate([getattr(self, name), getattr(other, name)])
                       for name in ("component", "face_force", "face_accel", "lower", "upper")))

    def on_faces(self, accel: np.ndarray) -> Boxes:
        """Each whole-sphere box as six, one per cube face: of ω̇'s directions where
        ``accel``, of W0's elsewhere."""
        copies = self.take(np.repeat(np.arange(len(self)), 6))
        faces, accel = np.tile(np.arange(6), len(self)), np.repeat(accel, 6)
        copies.face_force = np.where(accel, copies.face_force, faces)
        copies.face_accel = np.where(accel, faces, copies.face_accel)
        return copies


SPHERE = 6
"""The face code of a box that holds the whole sphere of W0 (or ω̇) directions; 0–5 are the
cube's faces ±x, ±y, ±z, and −1 marks a part of the envelope that is zero."""


def _initial_boxes(model: JointModel) -> Boxes:
    env = model.envelope
    theta_max = math.acos(min(1.0, model.omega_min / env.omega_max))
    cells = list(itertools.product(range(3), range(PHI_PIECES)))
    component, piece = (np.array(c) for c in zip(*cells))
    lower = np.zeros((len(cells), 7))
    upper = np.zeros((len(cells), 7))
    upper[:, 0], upper[:, 1] = theta_max, 1.0
    lower[:, 2] = 2 * math.pi * piece / PHI_PIECES
    upper[:, 2] = 2 * math.pi * (piece + 1) / PHI_PIECES
    faces = []
    for column, size in ((3, env.specific_force), (5, env.angular_accel)):
        lower[:, column:column + 2], upper[:, column:column + 2] = (-1.0, 1.0) if size else (0, 0)
        faces.append(np.full(len(cells), SPHERE if size else -1))
    return Boxes(component, faces[0], faces[1], lower, upper)


def _frames(component):
    """e_j, e_k, e_l (N, 3) each for rate component j."""
    eye = np.eye(3)
    return eye[component], eye[(component + 1) % 3], eye[(component + 2) % 3]


def _cube_points(face, u):
    """Points ±e_f + u1·e_f+1 + u2·e_f+2 of cube faces ``face`` (N) at u (N, …, 2): (N, …, 3)."""
    axis, sign = face % 3, np.where(face < 3, 1.0, -1.0)
    eye = np.eye(3)
    shape = (len(face),) + (1,) * (u.ndim - 2) + (3,)
    return ((sign[:, None] * eye[axis]).reshape(shape)
            + u[..., :1] * eye[(axis + 1) % 3].reshape(shape)
            + u[..., 1:] * eye[(axis + 2) % 3].reshape(shape))


def _on_sphere(face, u):
    """Directions c/|c| (N, 3) of the cube-face points c at u (N, 2) (:func:`_cube_points`); e_x
    for a whole-sphere box, zero where face is −1."""
    cube = _cube_points(np.where(face == SPHERE, 0, face), np.where(
        (face == SPHERE)[:, None], 0.0, u))
    return cube / np.linalg.norm(cube, axis=-1, keepdims=True) * (face >= 0)[:, None]


def box_states(model: JointModel, boxes: Boxes, x: np.ndarray):
    """The states at parameters ``x`` (N, 7) of ``boxes``: W0, ω, ω̇ (N, 3) each, and the
    derivatives of ω (N, 3, 3) in θ, s, φ."""
    env = model.envelope
    ej, ek, el = _frames(boxes.component)
    theta, s, phi = x[:, 0:1], x[:, 1:2], x[:, 2:3]
    across = np.cos(phi) * ek + np.sin(phi) * el
    turn = -np.sin(phi) * ek + np.cos(phi) * el
    omega = env.omega_max * (np.cos(theta) * ej + s * np.sin(theta) * across)
    d_omega = env.omega_max * np.stack([-np.sin(theta) * ej + s * np.cos(theta) * across,
                                        np.sin(theta) * across, s * np.sin(theta) * turn], -1)
    return (env.specific_force * _on_sphere(boxes.face_force, x[:, 3:5]), omega,
            env.angular_accel * _on_sphere(boxes.face_accel, x[:, 5:7]), d_omega)


def _rate_models(model: JointModel, omega, d_omega):
    """The rate's share of the parts (:func:`change_bounds`) at N rates: (N, n, 12), a on
    the accelerometer's frame (e, t_λ, t_μ) then k_e, k_λ, k_μ in x, y, z, and their
    derivatives (N, n, 12, 3) in θ, s, φ. From ``a = … + (ω·p)ω − ω²p`` and ``k_f = (ω·f)ω −
    ω²f − …`` (matrix products)."""
    p, frame = model.array.positions, model.frame
    squared = np.sum(omega**2, -1)[:, None, None]
    d_squared = 2.0 * np.matmul(omega[:, None, :], d_omega)[:, :, None, :]  # (N, 1, 1, 3)
    along_p, d_along_p = (omega @ p.T)[..., None], np.matmul(p, d_omega)[:, :, None, :]
    on_frame = np.einsum("ifc,nc->nif", frame, omega)
    d_on_frame = np.einsum("ifc,nck->nifk", frame, d_omega)
    frame_p = model.frame_p
    force = along_p * on_frame - squared * frame_p
    d_force = (d_along_p * on_frame[..., None] + along_p[..., None] * d_on_frame
               - d_squared * frame_p[None, :, :, None])
    turn = on_frame[..., None] * omega[:, None, None, :] - squared[..., None] * frame
    d_turn = (d_on_frame[:, :, :, None, :] * omega[:, None, None, :, None]
              + on_frame[..., None, None] * d_omega[:, None, None, :, :]
              - d_squared[..., None, :] * frame[None, ..., None])
    count, n = turn.shape[:2]
    return (np.concatenate([force, turn.reshape(count, n, 9)], 2),
            np.concatenate([d_force, d_turn.reshape(count, n, 9, 3)], 2))


def _force_linear(model: JointModel, specific_force, angular_accel):
    """The part of a(p_i) on each frame (…, n, 3) that W0 and ω̇ (…, 3) give: frame·W0 +
    ω̇·(p × frame)."""
    on_w0, on_accel, _ = model.linear_maps
    force = specific_force @ on_w0.T + angular_accel @ on_accel.T
    return force.reshape(force.shape[:-1] + (-1, 3))


def _turn_linear(model: JointModel, angular_accel):
    """The part of k_e, k_λ, k_μ (…, n, 9) that ω̇ (…, 3) gives: f × ω̇."""
    turn = angular_accel @ model.linear_maps[2].T
    return turn.reshape(turn.shape[:-1] + (-1, 9))


def _remainders(model: JointModel, half):
    """Bounds (N, n) on |a − model| and |k_e − model| over boxes of rate half-widths h (N, 3+).

    ``½|D²(ω×(ω×r))| ≤ (|ω'|² + Ω|ω''|)·|r|`` along any step of the box, with ``|ω'|² ≤
    Ω²(2h_θ² + h_s² + h_φ²)`` and ``|ω''| ≤ Ω·sqrt(h_θ⁴ + (h_θ² + 2h_θh_s + h_φ²)² + 4(h_θh_φ +
    h_sh_φ)²)`` (the partials of ω/Ω are sines and cosines). W0 and ω̇ enter a and k_e
    linearly, so they need no remainder (:func:`_cone_hulls`)."""
    env = model.envelope
    radius = np.linalg.norm(model.array.positions, axis=-1)
    h_theta, h_s, h_phi = half[:, 0], half[:, 1], half[:, 2]
    first = 2 * h_theta**2 + h_s**2 + h_phi**2
    second = np.sqrt(h_theta**4 + (h_theta**2 + 2 * h_theta * h_s + h_phi**2) ** 2
                     + 4 * (h_theta * h_phi + h_s * h_phi) ** 2)
    rate = env.omega_max**2 * (first + second)
    return rate[:, None] * radius, rate[:, None] * np.ones_like(radius)


def _cone_hulls(face, lower, upper):
    """Vertices (N, 8, 3) of a convex polytope that holds the directions c/|c| of each cube-
    face cell (u in [lower, upper], (N, 2)): the cone over the cell cut by two planes normal
    to its centre direction m, at m·x = 1 and at the smallest m·d_k of its corner directions
    d_k (the directions' edges are great-circle arcs, on which m·d has no interior minimum
    in m's hemisphere, and the angle to m is quasi-convex on the face, so no direction of
    the cell is nearer to the origin along m). Its excess over the sphere is second order in
    the cell's size. For a whole-sphere box the cube [−1, 1]³'s corners; one zero vertex
    where face is −1."""
    if np.all(face < 0):
        return np.zeros((len(face), 1, 3))
    corners = np.stack([np.stack([lower[:, 0], lower[:, 1]], -1),
                        np.stack([lower[:, 0], upper[:, 1]], -1),
                        np.stack([upper[:, 0], lower[:, 1]], -1),
                        np.stack([upper[:, 0], upper[:, 1]], -1)], 1)  # (N, 4, 2)
    on_face = np.where(face == SPHERE, 0, face)
    directions = _cube_points(on_face, corners)
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    middle = _on_sphere(on_face, 0.5 * (lower + upper))
    cosines = np.einsum("nkc,nc->nk", directions, middle)
    outer = directions / cosines[..., None]
    hull = np.concatenate([outer, outer * np.min(cosines, 1)[:, None, None]], 1)
    return np.where((face == SPHERE)[:, None, None], VERTICES, hull)


VERTICES = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
CHUNK_VALUES = 1 << 20
"""Boxes are bounded in chunks of at most this many vertex values: small enough to stay near
the cache (2^22 took 13 % longer than 2^20 with angular acceleration, 2^17 twice as long)."""


def _box_bounds(model: JointModel, boxes: Boxes, t: np.ndarray):
    """Rigorous upper bounds (lowering, raising) on how far the errors move the estimate of
    ω_j² over each box ((N,) each), how much each side of each box moves the bound (N, 7),
    to choose where to split, and the rate error bound E at each box centre (N,), a legal
    state. In chunks of boxes (CHUNK_VALUES)."""
    n = len(model.array.positions)
    per_box = len(VERTICES) * (64 if model.envelope.angular_accel > 0 else 8) * n * 6
    size = max(1, CHUNK_VALUES // per_box)
    parts = [_chunk_bounds(model, boxes.take(slice(start, start + size)), t)
             for start in range(0, len(boxes), size)]
    lowering, raising, moves, values = (np.concatenate(column) for column in zip(*parts))
    return (lowering, raising), moves, values


def _chunk_bounds(model: JointModel, boxes: Boxes, t: np.ndarray):
    """:func:`_box_bounds` of one chunk. The exact largest change of each reading is convex
    in its parts (:mod:`gfimu_design.physics.reading_change`), which are affine in W0, ω̇ and
    the rate's linear model; so its largest value over the box is at a vertex of rate steps
    (±h) × W0's hull × ω̇'s hull (:func:`_cone_hulls`), where :func:`change_bounds` bounds
    it, plus what the rate's remainder (:func:`_remainders`) can add."""
    env = model.envelope
    center = 0.5 * (boxes.lower + boxes.upper)
    half = 0.5 * (boxes.upper - boxes.lower)
    w0, omega, alpha, d_omega = box_states(model, boxes, center)
    rate_part, d_rate = _rate_models(model, omega, d_omega)
    w0_hull = _cone_hulls(boxes.face_force, boxes.lower[:, 3:5], boxes.upper[:, 3:5])
    alpha_hull = _cone_hulls(boxes.face_accel, boxes.lower[:, 5:7], boxes.upper[:, 5:7])
    rate = rate_part[:, None] + np.einsum("vk,nk,nick->nvic", VERTICES, half[:, :3], d_rate)
    # parts first, then boxes, accelerometers, rate vertices, W0's and ω̇'s hull vertices
    rate = np.transpose(rate, (3, 0, 2, 1))[..., None, None]  # (12, N, n, 8, 1, 1)
    force_linear = _force_linear(model, env.specific_force * w0_hull[:, :, None],
                                 env.angular_accel * alpha_hull[:, None, :])
    force_linear = np.transpose(force_linear, (4, 0, 3, 1, 2))[:, :, :, None]
    force = np.add(rate[:3], force_linear, out=np.empty(np.broadcast_shapes(
        rate[:3].shape, force_linear.shape)))  # (3, N, n, 8, VW, VA)
    turn_linear = _turn_linear(model, env.angular_accel * alpha_hull)  # (N, VA, n, 9)
    turns = rate[3:] + np.transpose(turn_linear, (3, 0, 2, 1))[:, :, :, None, None]
    w, sign = model.weights[boxes.component], model.signs[boxes.component]
    stiffness = _stiffness(omega, d_omega, half, env.angular_accel * alpha_hull)
    moved, = change_bounds(force, turns, stiffness[:, None, None, None, None],
                           model.sin_lam[:, None, None, None], sign[:, :, None, None, None], t,
                           directions=(-1.0,))
    values = np.einsum("ni...,ni->n...", moved, w).reshape(len(boxes), -1)
    on_force, on_turn = _remainders(model, half)
    rho = reach(t)
    slack = np.sum(w * (rho * on_force + t[5] * (1.0 + rho) * on_turn), -1)
    state_free = (t[0] + t[3] * model.noise_gain_rthz) * np.sum(w, -1)
    lowering = np.max(values, 1) + slack + state_free
    raising = lowering + asymmetry(stiffness, t) * np.sum(w, -1)
    excess = (_reach(model, rate_part, w, sign, stiffness, t, env.specific_force, w0_hull,
                     alpha, False),
              _reach(model, rate_part, w, sign, stiffness, t, env.angular_accel, alpha_hull,
                     w0, True))
    moves = _moves(half, values.reshape((len(boxes), 2, 2, 2) + force.shape[4:6]), slack,
                   excess)
    cosines = np.cos(boxes.lower[:, 0]), np.cos(boxes.upper[:, 0])
    moves[:, 0] += lowering * (cosines[0] - cosines[1]) / np.maximum(cosines[1], 1e-300)
    centre = state_bounds(model, w0, omega, alpha, boxes.component, t)
    omega_j = np.abs(omega[np.arange(len(boxes)), boxes.component])
    return lowering, raising, moves, rate_error_bound(centre[0], omega_j, raising=centre[1])


def _stiffness(omega, d_omega, half, angular_accel):
    """A bound (N,) on ‖K‖ at every vertex of each box's parts: ω² at the centre, plus the
    rate steps' change of ωωᵀ − ω²I (Frobenius norms of its derivatives, times the half-
    widths), plus the largest |ω̇| of the hull's vertices ``angular_accel`` (N, VA, 3)."""
    dot = np.einsum("nc,nck->nk", omega, d_omega)
    change = (np.einsum("nck,nd->nkcd", d_omega, omega)
              + np.einsum("nc,ndk->nkcd", omega, d_omega)
              - 2.0 * dot[..., None, None] * np.eye(3))
    steps = np.sum(half[:, :3] * np.linalg.norm(change, axis=(-2, -1)), -1)
    return (np.sum(omega**2, -1) + steps
            + np.max(np.linalg.norm(angular_accel, axis=-1), axis=-1))


def _reach(model: JointModel, rate_part, w, sign, stiffness, t, radius, hull, other,
           accel: bool):
    """What the hull's reach beyond the sphere adds to the lowering bound (N,): its value at
    the hull's vertices (times ``radius``) less at the same directions on the sphere, at the
    box's centre rate (``rate_part``) and the other direction's centre ``other``; ``accel``
    says the hull is ω̇'s; nothing where that part of the envelope is zero."""
    if radius == 0:
        return np.zeros(len(hull))
    norm = np.linalg.norm(hull, axis=-1, keepdims=True)
    on_sphere = np.divide(hull, norm, out=np.zeros_like(hull), where=norm > 0)
    points = radius * np.concatenate([hull, on_sphere], 1)
    w0, alpha = (other[:, None], points) if accel else (points, other[:, None])
    force = rate_part[:, None, :, :3] + _force_linear(model, w0, alpha)
    turns = rate_part[:, None, :, 3:] + _turn_linear(model, alpha)
    lowering, = change_bounds(np.moveaxis(force, -1, 0), np.moveaxis(turns, -1, 0),
                              stiffness[:, None, None], model.sin_lam, sign[:, None], t,
                              directions=(-1.0,))
    values = np.sum(lowering * w[:, None], -1)
    return np.max(values[:, :hull.shape[1]] - values[:, hull.shape[1]:], 1)


def _moves(half, values, slack, excess):
    """How much each side of each box moves its bound (N, 7): for θ, s, φ the largest change
    of D's linear model between the box's two faces across that side, plus a share of the
    rate's remainder ``slack`` (θ also moves |ω_j|'s range, which the caller adds); for W0
    and ω̇ the range of D over their hull's vertices plus what the hull's reach beyond the
    sphere can add (``excess``, a pair), shared between their two sides by width. ``values``
    is D at the vertices (N, 2, 2, 2, VW, VA)."""
    moves = np.zeros_like(half)
    for k in range(3):
        others = tuple(a for a in range(1, 6) if a != k + 1)
        moves[:, k] = np.max(np.abs(np.diff(values, axis=k + 1)), axis=others)[:, 0]
    hulls = (np.max(np.ptp(values, axis=4), axis=(1, 2, 3, 4)) + excess[0],
             np.max(np.ptp(values, axis=5), axis=(1, 2, 3, 4)) + excess[1])
    for columns, share in zip((slice(0, 3), slice(3, 5), slice(5, 7)), (slack,) + hulls):
        width = half[:, columns]
        moves[:, columns] += share[:, None] * width / np.maximum(
            np.sum(width, -1, keepdims=True), 1e-300)
    return moves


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


def _values(model: JointModel, boxes: Boxes, x, t):
    """E at parameters ``x`` (N, 7) of ``boxes`` (legal states: a per-state bound), and the
    states."""
    w0, omega, alpha, *_ = box_states(model, boxes, x)
    lowering, raising = state_bounds(model, w0, omega, alpha, boxes.component, t)
    omega_j = np.abs(omega[np.arange(len(boxes)), boxes.component])
    return rate_error_bound(lowering, omega_j, raising=raising), (w0, omega, alpha)


def _local_best(model: JointModel, boxes: Boxes, t, rng):
    """A good state to start the pruning from: random points of the state space, the best
    refined by shrinking random steps (kept within their boxes). Returns (E, parameters,
    index of its box)."""
    for accel, face in ((False, boxes.face_force), (True, boxes.face_accel)):
        if np.all(face == SPHERE):
            boxes = boxes.on_faces(np.full(len(boxes), accel))
    draws = np.repeat(np.arange(len(boxes)), LOCAL_DRAWS)
    cells = boxes.take(draws)
    x = cells.lower + rng.uniform(size=cells.lower.shape) * (cells.upper - cells.lower)
    values, _ = _values(model, cells, x, t)
    top = np.argsort(values)[-LOCAL_STARTS:]
    cells, x, values = cells.take(top), x[top], values[top]
    span = _initial_span(model)
    for step in np.geomspace(0.2, 1e-5, LOCAL_ROUNDS):
        trial = np.clip(x + step * span * rng.normal(size=x.shape), cells.lower, cells.upper)
        trial_values, _ = _values(model, cells, trial, t)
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
           seed: int = JOINT_SEARCH_SEED) -> WorstState:
    """Branch-and-bound for the largest rate error bound E over the envelope, tolerances
    ``t`` (by GAIN_NAMES). Starts from a local search's best state; prunes every box whose
    bound is at most ``certify_at`` or within ``rtol`` (relative) of the best state; stops
    when none is left, or, given ``stop_above``, as soon as a state exceeds it, or after
    ``max_nodes`` boxes (``upper`` is then the bound over the boxes left, still
    rigorous)."""
    boxes = _initial_boxes(model)
    omega_max = model.envelope.omega_max
    best, cell, x = _local_best(model, boxes, t, np.random.default_rng(seed))
    best_at = (cell, x)
    pruned_upper, nodes = 0.0, 0
    stopped = stop_above is not None and best > stop_above
    while len(boxes) and not stopped:
        nodes += len(boxes)
        (lowering, raising), moves, values = _box_bounds(model, boxes, t)
        top = int(np.argmax(values))
        if values[top] > best:
            center = 0.5 * (boxes.lower[top] + boxes.upper[top])
            best, best_at = float(values[top]), (boxes.take([top]), center[None, :])
        upper = rate_error_bound(lowering, omega_max * np.cos(boxes.upper[:, 0]),
                                 omega_max * np.cos(boxes.lower[:, 0]), raising)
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
    _, (w0, omega, alpha) = _values(model, cell, x, t)
    return WorstState(w0[0], omega[0], alpha[0], int(cell.component[0]), best,
                      max(pruned_upper, best) if not stopped or nodes else np.inf, nodes,
                      stopped)


def _split(boxes: Boxes, moves: np.ndarray) -> Boxes:
    """Each box halved across the side that moves its bound most; a whole-sphere box to be
    split in its directions becomes six, one per cube face."""
    widest = np.argmax(moves, axis=1)
    accel = widest >= 5
    sphere = (widest >= 3) & (np.where(accel, boxes.face_accel, boxes.face_force) == SPHERE)
    halves = boxes.take(~sphere)
    widest = widest[~sphere]
    rows = np.arange(len(halves))
    middle = 0.5 * (halves.lower[rows, widest] + halves.upper[rows, widest])
    low, high = halves.upper.copy(), halves.lower.copy()
    low[rows, widest], high[rows, widest] = middle, middle
    lower_half = Boxes(halves.component, halves.face_force, halves.face_accel, halves.lower, low)
    upper_half = Boxes(halves.component, halves.face_force, halves.face_accel, high,
                       halves.upper)
    return lower_half.join(upper_half).join(boxes.take(sphere).on_faces(accel[sphere]))
