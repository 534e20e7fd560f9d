"""The exact estimator (2) of the six-accelerometer unit of Fig. 2.

With ``s_x = A1 + A4``, ``s_y = A2 + A5``, ``s_z = A3 + A6`` (paper, eq. (2), restated from (1))::

    W0x = (A1 − A4)/2,   W0y = (A2 − A5)/2,   W0z = (A3 − A6)/2
    ωx² = (s_x − s_y − s_z)/(4v),  ωy² = (s_y − s_x − s_z)/(4v),  ωz² = (s_z − s_x − s_y)/(4v)

The readings do not depend on ω̇ in this layout, and the components of ω are found up to
their sign only: :func:`estimate_six` returns ``|ω_j| = sqrt(max(ω_j², 0))`` (a negative
estimate of ω_j², possible with reading errors at low rates, gives 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import positive


@dataclass(frozen=True)
class SixEstimate:
    """Estimates from N sets of six readings, (N, 3) each, SI units."""

    specific_force: np.ndarray
    omega_squared: np.ndarray

    @property
    def omega_abs(self) -> np.ndarray:
        """``|ω_j|`` estimated; the sign is not observable with this layout."""
        return np.sqrt(np.maximum(self.omega_squared, 0.0))


def estimate_six(readings, lever_arm: float) -> SixEstimate:
    """Apply (2) to readings (N, 6) ordered e1..e6 = +X, +Y, +Z, −X, −Y, −Z; ``v`` in m."""
    a = np.atleast_2d(np.asarray(readings, dtype=float))
    v = positive(lever_arm, "lever_arm")
    plus, minus = a[:, 0:3], a[:, 3:6]
    sums = plus + minus
    total = np.sum(sums, axis=1, keepdims=True)
    # s_x − s_y − s_z = 2·s_x − (s_x + s_y + s_z), likewise for y and z.
    return SixEstimate(specific_force=(plus - minus) / 2.0,
                       omega_squared=(2.0 * sums - total) / (4.0 * v))


# -- any array: the least-squares estimator of what the geometry observes -------------------

UNKNOWNS = ("W0x", "W0y", "W0z", "wdot_x", "wdot_y", "wdot_z",
            "wx*wx", "wy*wy", "wz*wz", "wx*wy", "wx*wz", "wy*wz")
"""The unknowns of (1), linear in the readings: specific force at O, angular acceleration,
and the six products ω_j·ω_k."""
SQUARES = slice(6, 9)
RATE_PRODUCTS = ((9, 0, 1), (10, 0, 2), (11, 1, 2))  # index of ω_j·ω_k, j, k
RANK_RTOL = 1e-10
ESTIMABLE_ATOL = 1e-9


def design_matrix(array) -> np.ndarray:
    """The (n, 12) matrix H of (1) written as ``A = H·x`` for x = UNKNOWNS (a batch of real
    units (..., n, 3) gives (..., n, 12)): :func:`design_rows` of its positions and axes."""
    return design_rows(array.positions, array.axes)


def design_rows(positions, directions) -> np.ndarray:
    """Rows ``h_i`` with ``(a(p_i), d_i) = h_i·x``: the specific force (1) at each position
    projected on each direction, linear in x = UNKNOWNS; shapes (..., n, 3) -> (..., n, 12).

    Row i: ``[d_i, p_i × d_i, c_i]`` with ``c_i`` the coefficients of the products in
    ``(ω, d)(ω, p) − (p, d)ω²``: ``d_j p_j − (p, d)`` for ω_j², ``d_j p_k + d_k p_j`` for ω_jω_k.
    A direction need not be a unit vector (the cross-axis error of a sensor is one).
    """
    p, d = np.asarray(positions, dtype=float), np.asarray(directions, dtype=float)
    p_dot_d = np.sum(p * d, axis=-1, keepdims=True)
    squares = d * p - p_dot_d
    products = np.stack([d[..., j] * p[..., k] + d[..., k] * p[..., j]
                         for _, j, k in RATE_PRODUCTS], axis=-1)
    return np.concatenate([d, np.cross(p, d), squares, products], axis=-1)


def unknowns(motion) -> np.ndarray:
    """x = UNKNOWNS of N motion states (N, 12): W0, ω̇ and the products ω_jω_k."""
    w = motion.omega
    products = np.stack([w[:, j] * w[:, k] for _, j, k in RATE_PRODUCTS], axis=-1)
    return np.concatenate([motion.specific_force, motion.angular_accel, w * w, products], -1)


@dataclass(frozen=True)
class LeastSquaresEstimator:
    """The least-squares estimator of the observable part of (1) for an array.

    ``rows`` (12, n) is the pseudo-inverse of the design matrix: ``x̂ = rows @ A`` gives the
    unique least-squares value of every *estimable* unknown (those in the row space of H);
    ``estimable`` says which. ω is recovered from the squares: ``|ω_j| = sqrt(max(ω_j², 0))``;
    where the products ω_jω_k are estimable too, their signs give the relative signs of the
    components. The global sign of ω is never observable (ω and −ω give the same readings):
    the convention is that the component of largest magnitude is reported positive.
    """

    rows: np.ndarray
    estimable: np.ndarray
    rank: int
    condition: float

    @classmethod
    def for_array(cls, array) -> LeastSquaresEstimator:
        h = design_matrix(array)
        singular = np.linalg.svd(h, compute_uv=False)
        rank = int(np.sum(singular > RANK_RTOL * singular[0]))
        rows = np.linalg.pinv(h, rcond=RANK_RTOL)
        estimable = np.all(np.abs(rows @ h - np.eye(12)) < ESTIMABLE_ATOL, axis=0)
        return cls(rows, estimable, rank, float(singular[0] / singular[rank - 1]))

    @property
    def observes_rate(self) -> bool:
        """Whether the three squares ω_j² are estimable (ω up to sign, without integration)."""
        return bool(np.all(self.estimable[SQUARES]))

    @property
    def observes_signs(self) -> bool:
        """Whether the products ω_jω_k are estimable too (relative signs of the components)."""
        return bool(np.all(self.estimable[9:]))

    def rate_error_gains(self) -> np.ndarray:
        """``‖g_j‖₁/2`` per component (1/m): first-order worst case ``Δω_j = gain·ΔA/|ω_j|``.

        From the estimator's row g_j of ω_j²: ``|δ(ω_j²)| ≤ ‖g_j‖₁·ΔA`` and
        ``δω_j = δ(ω_j²)/(2ω_j)``. For the six-unit of Fig. 2, ``3/(4v)``: the exact convention.
        """
        return np.sum(np.abs(self.rows[SQUARES]), axis=1) / 2.0

    def estimate(self, readings) -> tuple[np.ndarray, np.ndarray]:
        """The estimated unknowns (N, 12; NaN where not estimable) and ω (N, 3)."""
        a = np.atleast_2d(np.asarray(readings, dtype=float))
        x = a @ self.rows.T
        x[:, ~self.estimable] = np.nan
        omega = np.sqrt(np.maximum(x[:, SQUARES], 0.0))
        if self.observes_signs:
            omega = _signed(omega, x)
        return x, omega


def _signed(magnitudes: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Components signed relative to the largest one (taken positive), from the signs of its
    products with the other two."""
    largest = np.argmax(magnitudes, axis=1)
    signs = np.ones_like(magnitudes)
    for index, j, k in RATE_PRODUCTS:
        sign = np.sign(x[:, index])
        signs[:, k] = np.where(largest == j, sign, signs[:, k])
        signs[:, j] = np.where(largest == k, sign, signs[:, j])
    return magnitudes * np.where(signs == 0, 1.0, signs)
