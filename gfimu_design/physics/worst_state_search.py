"""The joint worst case over the envelope: the largest rate error bound E of
:mod:`gfimu_design.physics.joint_worst_case` over every motion state, certified.

**Over the envelope** :func:`search` maximises E by branch-and-bound over the state space,
parametrised as a box: per component j, ``ω = Ω·(cos θ·e_j + s·sin θ·(cos φ·e_k + sin φ·e_l))``
with ``Ω cos θ ≥ ω*``, s ∈ [0, 1], φ ∈ [0, 2π) (every rate with ω_j ≥ ω*, |ω| ≤ Ω; ω and −ω
read alike), and W0, ω̇ on their spheres (the exact worst change is convex in each, so the
sphere holds the maximum): first the whole sphere, then the faces of a cube, ``W0 =
F·u/|u|``, halved as needed. Over a box the rate's part of a(p_i) and of k_f = Kᵀf (f = e,
u, w) is its linear Taylor model plus a remainder bounded from the second derivatives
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

from .joint_worst_case import JointModel, force_linear, rate_error_bound, state_bounds, turn_linear
from .reading_change import asymmetry, change_bounds, reach
from .search_watch import watcher

RTOL = 3e-3
MAX_NODES = 400_000
PHI_PIECES = 8
LOCAL_DRAWS = 16  # random points per initial box
LOCAL_STARTS = 16
LOCAL_ROUNDS = 12
LOCAL_TRIALS = 8
"""The local search (:func:`_local_best`): LOCAL_STARTS of the draws refined in LOCAL_ROUNDS
rounds of LOCAL_TRIALS steps each. It found as good a worst state as 64 draws per box and
48 starts refined one step at a time in 40 rounds, in a quarter of the time (65 ms less per
search at the default design: the rounds, not the states, cost; benchmarks/run.py)."""
JOINT_SEARCH_SEED = 20261214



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
    the accelerometer's frame (e, u, w) then k_e, k_u, k_w in x, y, z, and their
    derivatives (N, n, 12, 3) in θ, s, φ. From ``a = … + (ω·p)ω − ω²p`` and ``k_f = (ω·f)ω −
    ω²f − …`` (matrix products)."""
    p, frame = model.array.positions, model.frame
    squared = np.sum(omega**2, -1)[:, None, None]
    d_squared = 2.0 * np.matmul(omega[:, None, :], d_omega)[:, :, None, :]  # (N, 1, 1, 3)
    along_p, d_along_p = (omega @ p.T)[..., None], np.matmul(p, d_omega)[:, :, None, :]
    on_frame = np.einsum("ifc,nc->nif", frame, omega)
    d_on_frame = np.matmul(frame[None], d_omega[:, None])  # (N, n, 3, 3): f, then k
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
    steps = VERTICES.T[None] * half[:, :3, None]  # (N, 3, 8): the rate vertices' steps
    rate = rate_part[..., None] + np.matmul(d_rate, steps[:, None])  # (N, n, 12, 8)
    # parts first, then boxes, accelerometers, rate vertices, W0's and ω̇'s hull vertices
    rate = np.transpose(rate, (2, 0, 1, 3))[..., None, None]  # (12, N, n, 8, 1, 1)
    from_w0_accel = force_linear(model, env.specific_force * w0_hull[:, :, None],
                                 env.angular_accel * alpha_hull[:, None, :])
    from_w0_accel = np.transpose(from_w0_accel, (4, 0, 3, 1, 2))[:, :, :, None]
    force = np.add(rate[:3], from_w0_accel, out=np.empty(np.broadcast_shapes(
        rate[:3].shape, from_w0_accel.shape)))  # (3, N, n, 8, VW, VA)
    from_accel = turn_linear(model, env.angular_accel * alpha_hull)  # (N, VA, n, 9)
    turns = rate[3:] + np.transpose(from_accel, (3, 0, 2, 1))[:, :, :, None, None]
    w, sign = model.weights[boxes.component], model.signs[boxes.component]
    stiffness = _stiffness(omega, d_omega, half, env.angular_accel * alpha_hull)
    moved, = change_bounds(force, turns, stiffness[:, None, None, None, None],
                           sign[:, :, None, None, None], t,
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
    force = rate_part[:, None, :, :3] + force_linear(model, w0, alpha)
    turns = rate_part[:, None, :, 3:] + turn_linear(model, alpha)
    lowering, = change_bounds(np.moveaxis(force, -1, 0), np.moveaxis(turns, -1, 0),
                              stiffness[:, None, None], sign[:, None], t,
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
class SearchStart:
    """A warm start of :func:`search`: a partition of the state space into ``boxes`` (those
    a search ended with: it bounded and pruned them, or had them left) and a state, given by
    its ``cell`` (one box) and parameters ``x`` (1, 7). The state space depends on the
    envelope and ω* only, so it serves any sheet and lever arm of the same envelope."""

    boxes: Boxes
    cell: Boxes
    x: np.ndarray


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
    start: SearchStart | None = None
    """Where a search of a nearby sheet may start (the boxes this one ended with, and its
    best state's box and parameters)."""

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
    LOCAL_STARTS refined (:func:`_refined`). Returns (E, its box, its parameters (1, 7))."""
    for accel, face in ((False, boxes.face_force), (True, boxes.face_accel)):
        if np.all(face == SPHERE):
            boxes = boxes.on_faces(np.full(len(boxes), accel))
    draws = np.repeat(np.arange(len(boxes)), LOCAL_DRAWS)
    cells = boxes.take(draws)
    x = cells.lower + rng.uniform(size=cells.lower.shape) * (cells.upper - cells.lower)
    values, _ = _values(model, cells, x, t)
    top = np.argsort(values)[-LOCAL_STARTS:]
    return _refined(model, cells.take(top), x[top], values[top], t, rng)


def _refined(model: JointModel, cells: Boxes, x, values, t, rng):
    """The states at parameters ``x`` (of ``cells``, E ``values``) refined by shrinking
    random steps, LOCAL_TRIALS per state and round, each kept in its box; the best of them
    (E, its box, its parameters (1, 7))."""
    starts = np.arange(len(x))
    trials = cells.take(np.repeat(starts, LOCAL_TRIALS))
    span = _initial_span(model)
    for step in np.geomspace(0.2, 1e-5, LOCAL_ROUNDS):
        steps = step * span * rng.normal(size=trials.lower.shape)
        flat = np.clip(np.repeat(x, LOCAL_TRIALS, 0) + steps, trials.lower, trials.upper)
        trial = flat.reshape(len(x), LOCAL_TRIALS, -1)
        trial_values = _values(model, trials, flat, t)[0].reshape(len(x), LOCAL_TRIALS)
        pick = np.argmax(trial_values, 1)
        better = trial_values[starts, pick] > values
        x[better], values[better] = trial[starts, pick][better], trial_values[starts, pick][better]
    best = int(np.argmax(values))
    return float(values[best]), cells.take([best]), x[best:best + 1]


def _initial_span(model: JointModel) -> np.ndarray:
    """The width of each parameter's full range (θ, s, φ, u_W, u_α)."""
    theta_max = math.acos(min(1.0, model.omega_min / model.envelope.omega_max))
    return np.array([theta_max, 1.0, 2 * math.pi, 2.0, 2.0, 2.0, 2.0])


def search(model: JointModel, t: np.ndarray, rtol: float = RTOL, stop_above: float | None = None,
           certify_at: float = 0.0, max_nodes: int = MAX_NODES,
           seed: int = JOINT_SEARCH_SEED, start: SearchStart | None = None) -> WorstState:
    """Branch-and-bound for the largest rate error bound E over the envelope, tolerances
    ``t`` (by GAIN_NAMES). Starts from a local search's best state (given a ``start``: its
    state refined, and its boxes instead of the whole state space); prunes every box whose
    bound is at most ``certify_at`` or within ``rtol`` (relative) of the best state; stops
    when none is left, or, given ``stop_above``, as soon as a state exceeds it, or after
    ``max_nodes`` boxes (``upper`` is then the bound over the boxes left, still
    rigorous). The result's ``start`` is where a search of a nearby sheet may start."""
    rng = np.random.default_rng(seed)
    if start is None:
        boxes = _initial_boxes(model)
        best, cell, x = _local_best(model, boxes, t, rng)
    else:
        boxes = start.boxes
        values, _ = _values(model, start.cell, start.x, t)
        best, cell, x = _refined(model, start.cell, start.x.copy(), values, t, rng)
    best_at = (cell, x)
    omega_max = model.envelope.omega_max
    pruned_upper, nodes, leaves = 0.0, 0, []
    stopped = stop_above is not None and best > stop_above
    watch = watcher()
    while len(boxes) and not stopped:
        nodes += len(boxes)
        if watch is not None:
            watch(len(boxes))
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
            leaves.append(boxes.take(~keep))
        kept = np.flatnonzero(keep)
        boxes = _split(boxes.take(kept), moves[kept])
    cell, x = best_at
    _, (w0, omega, alpha) = _values(model, cell, x, t)
    partition = functools.reduce(Boxes.join, leaves, boxes)
    return WorstState(w0[0], omega[0], alpha[0], int(cell.component[0]), best,
                      max(pruned_upper, best) if not stopped or nodes else np.inf, nodes,
                      stopped, SearchStart(partition, cell, x))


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
