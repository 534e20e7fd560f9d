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

from .validation import positive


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
