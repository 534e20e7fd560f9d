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
``q(x) ± (2|Q_jx|·h + hᵀ|Q_j|h)`` (exact for a quadratic), which bounds the rate error over
the box by :func:`~gfimu_design.physics.joint_worst_case.rate_error_bound`; the box's centre,
pulled inside |ω| ≤ Ω, is a legal state whose error is a per-unit lower bound. The bound
closes quadratically as boxes shrink.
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
    """Q_j (U, 3, 3, 3) in the coordinates (w, y_1, y_2) = (ω_j, ω_{j+1}, ω_{j+2}) of each j."""
    found = np.empty_like(quadratic)
    for j in range(3):
        order = [j, (j + 1) % 3, (j + 2) % 3]
        found[:, j] = quadratic[:, j][:, order][:, :, order]
    return found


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
    parts = [_search(UnitForms(*(getattr(forms, name)[start:start + CHUNK_UNITS]
                                 for name in ("quadratic", "offset", "reach", "force_gain",
                                              "accel_gain")), forms.noise_signs),
                     omega_min, omega_max, rate_error, rtol, max_rounds)
             for start in range(0, forms.offset.shape[0], CHUNK_UNITS)]
    return UnitWorst(*(np.concatenate([getattr(part, name) for part in parts])
                       for name in ("value", "upper", "component", "omega", "raising")))


def _search(forms: UnitForms, omega_min: float, omega_max: float, rate_error: float,
            rtol: float, max_rounds: int) -> UnitWorst:
    """:func:`unit_worst_errors` of one chunk of units."""
    units = forms.offset.shape[0]
    frame_q = _in_frame(forms.quadratic).reshape(units * 3, 3, 3)
    offset, reach = forms.offset.reshape(-1), forms.reach.reshape(-1)
    problems, lower, upper = _initial(units, omega_min, omega_max)
    best = np.full(units, -1.0)
    best_point = np.zeros((units, 3))
    best_problem = np.zeros(units, dtype=int)
    best_raising = np.zeros(units, dtype=bool)
    pruned = np.zeros(units)
    for _ in range(max_rounds):
        if not len(problems) or len(problems) > MAX_BOXES:
            break
        centre, half = 0.5 * (lower + upper), 0.5 * (upper - lower)
        q_form = frame_q[problems]
        point = _legal(centre, omega_max)
        values, raising = _errors_at(point[:, 0], np.einsum(
            "bi,bij,bj->b", point, q_form, point) + offset[problems], reach[problems])
        unit = problems // 3
        _keep_best(values, unit, point, problems, raising, best, best_point, best_problem,
                   best_raising)
        slope = np.abs(np.einsum("bij,bj->bi", q_form, centre))
        spread = 2.0 * np.sum(slope * half, -1) + np.einsum(
            "bi,bij,bj->b", half, np.abs(q_form), half)
        q_mid = np.einsum("bi,bij,bj->b", centre, q_form, centre) + offset[problems]
        bound = rate_error_bound(np.maximum(-(q_mid - spread - reach[problems]), 0.0),
                                 lower[:, 0], upper[:, 0],
                                 np.maximum(q_mid + spread + reach[problems], 0.0))
        settled = best[unit] * (1.0 + rtol)
        undecided = (best[unit] <= rate_error) & (bound > rate_error)
        keep = (bound > settled) | undecided
        np.maximum.at(pruned, unit[~keep], bound[~keep])
        inside = _reaches(lower, upper, omega_max)
        keep &= inside
        problems, lower, upper = _split(problems[keep], lower[keep], upper[keep],
                                        slope[keep] * half[keep] + half[keep] * np.abs(
                                            q_mid[keep] + reach[problems[keep]])[:, None]
                                        * np.array([1.0 / omega_min, 0.0, 0.0]))
    left = np.zeros(units)
    if len(problems):  # the rounds ran out: bound what is left
        centre, half = 0.5 * (lower + upper), 0.5 * (upper - lower)
        q_form = frame_q[problems]
        spread = (2.0 * np.sum(np.abs(np.einsum("bij,bj->bi", q_form, centre)) * half, -1)
                  + np.einsum("bi,bij,bj->b", half, np.abs(q_form), half))
        q_mid = np.einsum("bi,bij,bj->b", centre, q_form, centre) + offset[problems]
        np.maximum.at(left, problems // 3, rate_error_bound(
            np.maximum(-(q_mid - spread - reach[problems]), 0.0), lower[:, 0], upper[:, 0],
            np.maximum(q_mid + spread + reach[problems], 0.0)))
    component = best_problem % 3
    omega = np.zeros((units, 3))
    rows = np.arange(units)
    for axis in range(3):
        omega[rows, (component + axis) % 3] = best_point[:, axis]
    return UnitWorst(best, np.maximum.reduce([best, pruned, left]), component, omega,
                     best_raising)


def _keep_best(values, unit, point, problems, raising, best, best_point, best_problem,
               best_raising) -> None:
    """Each unit's best state so far updated, in place, from the states ``values`` of boxes
    of ``unit``."""
    order = np.lexsort((values, unit))
    last = np.r_[unit[order][1:] != unit[order][:-1], True]
    top = order[last]
    better = values[top] > best[unit[top]]
    chosen, owner = top[better], unit[top][better]
    best[owner] = values[chosen]
    best_point[owner] = point[chosen]
    best_problem[owner] = problems[chosen]
    best_raising[owner] = raising[chosen]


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
