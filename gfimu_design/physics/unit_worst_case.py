"""One real unit's own worst case over the envelope, certified: the largest rate error a
unit with fixed static errors (drawn from production, say) gives at any motion state.

**A unit's error is a quadratic form of the rate.** A real unit reads ``A = H*·x + b + n``
with x = UNKNOWNS (W0, ω̇, the products ω_jω_k) and ``H* = (1 + s)·H(p*, e*) + H(p*, c)`` the
design rows of its real positions and axes and of its cross-axis vectors
(:func:`~gfimu_design.physics.estimator.design_rows`). The nominal estimator's row g_j of
ω_j² then reads ``ω_j² + D_j`` with, exactly::

    D_j = g_j·(H* − H)·x + g_j·b + g_j·n = α_j·W0 + β_j·ω̇ + ωᵀQ_jω + c_j + g_j·n

(α_j, β_j the W0 and ω̇ columns of ``g_j(H* − H)``, Q_j the symmetric matrix of its product
columns, c_j = g_j·b). W0 and ω̇ range over balls of radius F and |ω̇|max independently of
ω, and the noise takes its worst sign at k·σ (as in the joint grade), so at a rate ω the
change is anywhere in ``[q − R, q + R]`` with ``q = ωᵀQ_jω + c_j`` and ``R_j = F|α_j| +
|ω̇|max·|β_j| + kσ‖g_j‖₁`` — both ends attained. The rate error ``|sqrt(ω_j² + D) − |ω_j||`` is
quasi-convex in D, so its largest value at ω is at one of the two ends.

**Over the rates** ω = w·e_j + y (y ⊥ e_j, |ω| ≤ Ω, w = |ω_j| ≥ ω*; ω and −ω read alike):
:func:`unit_worst_errors` runs a branch-and-bound over boxes of (w, y_1, y_2), for every
unit and component at once. Over a box of centre x and half-widths h, ``q`` lies within
``q(x) ± (2|Q_jx|·h + hᵀ|Q_j|h)`` (rigorous: a quadratic's expansion ends at its second
order), which bounds the rate error over
the box by :func:`~gfimu_design.physics.joint_worst_case.rate_error_bound`; the point of the
box at its least w (the error grows as the rate falls) and the centre of its y, pulled
inside |ω| ≤ Ω, is a legal state whose error is a per-unit lower bound. The gap between
the two closes in proportion to the boxes' size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .array import AccelerometerArray
from .envelope import MotionEnvelope
from .estimator import SQUARES, LeastSquaresEstimator, design_matrix, design_rows
from .joint_worst_case import rate_error_bound

RTOL = 1e-3
"""Each unit's worst rate error is found to this relative precision (its certified upper
bound within RTOL of a state it attains), beyond what a pass or fail at Δω* needs."""
MAX_ROUNDS = 60
"""Rounds of halving (a box's sides shrink by 2^(−rounds/3)); a unit left undecided at Δω*
after them is counted as failing."""
MAX_BOXES = 1 << 19
"""Boxes a chunk of units may hold; beyond, the search stops and bounds what is left."""
W_PIECES, Y_PIECES = 4, 4
_PRODUCT_PAIRS = ((0, 1), (0, 2), (1, 2))  # the product columns 9, 10, 11 of UNKNOWNS


@dataclass(frozen=True)
class UnitForms:
    """What the worst case of U units needs, per unit and rate component j (leading axes
    (U, 3)): Q_j (…, 3, 3), c_j, R_j (module docstring); and α_j, β_j (…, 3) and the
    estimator's signs (3, n), to rebuild a unit's worst state."""

    quadratic: np.ndarray
    offset: np.ndarray
    reach: np.ndarray
    force_gain: np.ndarray
    accel_gain: np.ndarray
    noise_signs: np.ndarray

    def chunk(self, units: slice) -> UnitForms:
        """The forms of some of the units."""
        return UnitForms(self.quadratic[units], self.offset[units], self.reach[units],
                         self.force_gain[units], self.accel_gain[units], self.noise_signs)


def unit_forms(array: AccelerometerArray, errors: dict, envelope: MotionEnvelope,
               noise_k_sigma: float) -> UnitForms:
    """The forms of U real units of the nominal ``array`` (its size) with static ``errors``
    (keys dp, tilt, bias, scale, cross: (U, n, 3) or (U, n), SI, as
    :func:`~gfimu_design.physics.witness.imperfect_readings` takes them) in ``envelope``,
    noise at ``noise_k_sigma`` (k·σ, m/s²) of worst sign."""
    rows = LeastSquaresEstimator.for_array(array).rows[SQUARES]  # (3, n)
    real = array.installed(errors["dp"], errors["tilt"])
    sensing = ((1.0 + errors["scale"])[..., None] * design_rows(real.positions, real.axes)
               + design_rows(real.positions, errors["cross"]))  # (U, n, 12)
    change = np.matmul(rows, sensing) - rows @ design_matrix(array)  # (U, 3, 12)
    squares, products = change[..., 6:9], change[..., 9:12]
    quadratic = np.zeros(change.shape[:-1] + (3, 3))
    quadratic[..., [0, 1, 2], [0, 1, 2]] = squares
    for column, (j, k) in enumerate(_PRODUCT_PAIRS):
        quadratic[..., j, k] = quadratic[..., k, j] = 0.5 * products[..., column]
    force_gain, accel_gain = change[..., 0:3], change[..., 3:6]
    reach = (envelope.specific_force * np.linalg.norm(force_gain, axis=-1)
             + envelope.angular_accel * np.linalg.norm(accel_gain, axis=-1)
             + noise_k_sigma * np.sum(np.abs(rows), -1))
    return UnitForms(quadratic, errors["bias"] @ rows.T, reach, force_gain, accel_gain,
                     np.where(rows >= 0, 1.0, -1.0))


@dataclass(frozen=True)
class UnitWorst:
    """Each unit's worst case (U,): the rate error it attains at a legal state (``value``,
    rad/s), the certified upper bound over every state (``upper``), and that state: the rate
    component, ω (U, 3), and ``raising`` (the estimate of ω_j² moved up, else down)."""

    value: np.ndarray
    upper: np.ndarray
    component: np.ndarray
    omega: np.ndarray
    raising: np.ndarray

    def meets(self, rate_error: float) -> np.ndarray:
        """Which units are proved to meet ``rate_error`` at every state (upper bound within)."""
        return self.upper <= rate_error


def _in_frame(quadratic: np.ndarray) -> np.ndarray:
    """Q_j (U, 3, 3, 3) in the coordinates (w, y_1, y_2) = (ω_j, ω_{j+1}, ω_{j+2}) of each j,
    as its six entries (U, 3, 6): the diagonal, then (0, 1), (0, 2), (1, 2)."""
    found = np.empty(quadratic.shape[:2] + (6,))
    for j in range(3):
        order = [j, (j + 1) % 3, (j + 2) % 3]
        q = quadratic[:, j][:, order][:, :, order]
        found[:, j] = np.stack([q[:, 0, 0], q[:, 1, 1], q[:, 2, 2], q[:, 0, 1], q[:, 0, 2],
                                q[:, 1, 2]], -1)
    return found


def _quadratic(f: np.ndarray, x: np.ndarray) -> np.ndarray:
    """xᵀQx (B,) for the six entries ``f`` (B, 6) of symmetric Q and points x (B, 3)."""
    x0, x1, x2 = x[:, 0], x[:, 1], x[:, 2]
    return (f[:, 0] * x0 * x0 + f[:, 1] * x1 * x1 + f[:, 2] * x2 * x2
            + 2.0 * (f[:, 3] * x0 * x1 + f[:, 4] * x0 * x2 + f[:, 5] * x1 * x2))


def _slopes(f: np.ndarray, x: np.ndarray) -> np.ndarray:
    """|Q·x| (B, 3) for the six entries ``f`` (B, 6) of symmetric Q."""
    x0, x1, x2 = x[:, 0], x[:, 1], x[:, 2]
    return np.abs(np.stack([f[:, 0] * x0 + f[:, 3] * x1 + f[:, 4] * x2,
                            f[:, 3] * x0 + f[:, 1] * x1 + f[:, 5] * x2,
                            f[:, 4] * x0 + f[:, 5] * x1 + f[:, 2] * x2], -1))


def _box_bounds(f, offset, reach, lower, upper):
    """Upper bounds (B,) on the rate error over boxes [lower, upper] (B, 3) of (w, y), for
    forms of six entries ``f`` (B, 6), ``offset`` and ``reach`` (B,): q within its centre
    value ± (2|Qx|·h + hᵀ|Q|h). Also what moves the bound across each side (B, 3), to split
    by, and the boxes' centres."""
    centre, half = 0.5 * (lower + upper), 0.5 * (upper - lower)
    slope = _slopes(f, centre) * half
    spread = 2.0 * np.sum(slope, -1) + _quadratic(np.abs(f), half)
    middle = _quadratic(f, centre) + offset
    bound = rate_error_bound(np.maximum(reach - middle + spread, 0.0), lower[:, 0],
                             upper[:, 0], np.maximum(middle + spread + reach, 0.0))
    slope[:, 0] += half[:, 0] * np.abs(middle + reach) / np.maximum(lower[:, 0], 1e-300)
    return bound, slope, centre


def _errors_at(w, q, reach):
    """The rate error (…) at |ω_j| = w with the change of ω_j² anywhere in [q − R, q + R], and
    whether its larger end is the raised one."""
    def error(change):
        inside = w * w + change
        return np.where(inside > 0, np.abs(change) / (np.sqrt(np.maximum(inside, 0.0)) + w), w)
    lowered, raised = error(q - reach), error(q + reach)
    return np.maximum(lowered, raised), raised >= lowered


def _initial(units: int, omega_min: float, omega_max: float):
    """The boxes (problem, lower (B, 3), upper (B, 3)) covering every unit × component."""
    span = math.sqrt(max(omega_max**2 - omega_min**2, 0.0))
    w_edges = np.linspace(omega_min, omega_max, W_PIECES + 1)
    y_edges = np.linspace(-span, span, Y_PIECES + 1)
    cells = [(w_edges[a], w_edges[a + 1], y_edges[b], y_edges[b + 1], y_edges[c],
              y_edges[c + 1]) for a in range(W_PIECES) for b in range(Y_PIECES)
             for c in range(Y_PIECES)]
    cell = np.array(cells)
    lower, upper = cell[:, 0::2], cell[:, 1::2]
    problems = np.repeat(np.arange(units * 3), len(cells))
    return problems, np.tile(lower, (units * 3, 1)), np.tile(upper, (units * 3, 1))


def _legal(centre: np.ndarray, omega_max: float) -> np.ndarray:
    """Points (B, 3) of (w, y) pulled inside |ω| ≤ Ω (y shortened where it must be)."""
    y = centre[:, 1:]
    room = np.sqrt(np.maximum(omega_max**2 - centre[:, 0] ** 2, 0.0))
    size = np.linalg.norm(y, axis=-1)
    scale = np.where(size > room, room / np.where(size > 0, size, 1.0), 1.0)
    return np.concatenate([centre[:, :1], y * scale[:, None]], 1)


CHUNK_UNITS = 256
"""Units searched together (their boxes held at once: a few MB per round)."""


def unit_worst_errors(forms: UnitForms, omega_min: float, omega_max: float,
                      rate_error: float, rtol: float = RTOL,
                      max_rounds: int = MAX_ROUNDS) -> UnitWorst:
    """Every unit's worst rate error over rates with a component of at least ``omega_min``
    and |ω| ≤ ``omega_max`` (module docstring), to ``rtol``, and decided at ``rate_error``
    (Δω*): refinement goes on for a unit until its upper bound is within ``rtol`` of its best
    state and on the same side of Δω*, or for ``max_rounds`` rounds. CHUNK_UNITS at a time."""
    parts = [_search(forms.chunk(slice(start, start + CHUNK_UNITS)), omega_min, omega_max,
                     rate_error, rtol, max_rounds)
             for start in range(0, forms.offset.shape[0], CHUNK_UNITS)]
    return UnitWorst(*(np.concatenate([getattr(part, name) for part in parts])
                       for name in ("value", "upper", "component", "omega", "raising")))


def _search(forms: UnitForms, omega_min: float, omega_max: float, rate_error: float,
            rtol: float, max_rounds: int) -> UnitWorst:
    """:func:`unit_worst_errors` of one chunk of units."""
    units = forms.offset.shape[0]
    entries = _in_frame(forms.quadratic).reshape(units * 3, 6)
    offset, reach = forms.offset.reshape(-1), forms.reach.reshape(-1)
    problems, lower, upper = _initial(units, omega_min, omega_max)
    best = _Best(units)
    pruned = np.zeros(units)
    for _ in range(max_rounds):
        if not len(problems) or len(problems) > MAX_BOXES:
            break
        f, unit = entries[problems], problems // 3
        bound, moves, centre = _box_bounds(f, offset[problems], reach[problems], lower, upper)
        point = _legal(np.concatenate([lower[:, :1], centre[:, 1:]], 1), omega_max)
        values, raising = _errors_at(point[:, 0], _quadratic(f, point) + offset[problems],
                                     reach[problems])
        best.update(values, unit, point, problems, raising)
        undecided = (best.value[unit] <= rate_error) & (bound > rate_error)
        keep = (bound > best.value[unit] * (1.0 + rtol)) | undecided
        np.maximum.at(pruned, unit[~keep], bound[~keep])
        keep &= _reaches(lower, upper, omega_max)
        problems, lower, upper = _split(problems[keep], lower[keep], upper[keep], moves[keep])
    if len(problems):  # the rounds ran out: bound what is left
        left, _, _ = _box_bounds(entries[problems], offset[problems], reach[problems], lower,
                                 upper)
        np.maximum.at(pruned, problems // 3, left)
    return best.found(pruned)


class _Best:
    """Each unit's best state so far: its rate error, point (w, y), problem (unit·3 + j) and
    which end of the change it is at."""

    def __init__(self, units: int):
        self.value = np.full(units, -1.0)
        self.point = np.zeros((units, 3))
        self.problem = np.zeros(units, dtype=int)
        self.raising = np.zeros(units, dtype=bool)

    def update(self, values, unit, point, problems, raising) -> None:
        """Kept where the states ``values`` of boxes of ``unit`` beat it."""
        top = np.full(len(self.value), -np.inf)
        np.maximum.at(top, unit, values)
        hit = np.flatnonzero((values >= top[unit]) & (top[unit] > self.value[unit]))
        owner, first = np.unique(unit[hit], return_index=True)
        chosen = hit[first]
        self.value[owner] = values[chosen]
        self.point[owner] = point[chosen]
        self.problem[owner] = problems[chosen]
        self.raising[owner] = raising[chosen]

    def found(self, pruned: np.ndarray) -> UnitWorst:
        """The UnitWorst of these states, with ``pruned`` the bound over the boxes let go."""
        component = self.problem % 3
        omega = np.zeros((len(self.value), 3))
        rows = np.arange(len(self.value))
        for axis in range(3):
            omega[rows, (component + axis) % 3] = self.point[:, axis]
        return UnitWorst(self.value, np.maximum(self.value, pruned), component, omega,
                         self.raising)


def _reaches(lower, upper, omega_max: float) -> np.ndarray:
    """Which boxes hold a point with |ω| ≤ Ω (the nearest point of the box to the origin)."""
    nearest = np.where(lower > 0, lower, np.where(upper < 0, upper, 0.0))
    return np.sum(nearest**2, -1) <= omega_max**2 * (1.0 + 1e-12)


def _split(problems, lower, upper, moves):
    """Each box halved across the side that moves its bound most."""
    side = np.argmax(moves, axis=1)
    rows = np.arange(len(problems))
    middle = 0.5 * (lower[rows, side] + upper[rows, side])
    low_upper, high_lower = upper.copy(), lower.copy()
    low_upper[rows, side] = middle
    high_lower[rows, side] = middle
    return (np.concatenate([problems, problems]), np.concatenate([lower, high_lower]),
            np.concatenate([low_upper, upper]))


def worst_state(forms: UnitForms, worst: UnitWorst, unit: int, envelope: MotionEnvelope):
    """The motion state (W0, ω, ω̇; (3,) each) at which ``unit`` attains its worst, and the
    signs (n,) its noise takes there: W0 and ω̇ along ±α_j, ±β_j, the noise along ±g_j, all
    the way the worst end of the change goes."""
    j = int(worst.component[unit])
    sign = 1.0 if worst.raising[unit] else -1.0

    def along(gain, radius):
        size = np.linalg.norm(gain)
        return sign * radius * gain / size if size > 0 else np.zeros(3)
    return ((along(forms.force_gain[unit, j], envelope.specific_force),
             worst.omega[unit].copy(),
             along(forms.accel_gain[unit, j], envelope.angular_accel)),
            sign * forms.noise_signs[j])
