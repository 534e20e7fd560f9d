"""Installation (residual calibration) errors (8)–(10) and their effect on a reading.

A real accelerometer sits at ``p* = p + δp`` with ``|δp| ≤ η`` (8) and senses along the axis
of angles ``λ + δλ, μ + δμ`` with ``|δλ|, |δμ| ≤ ε`` (9). To first order its reading changes by
(paper, between (9) and (10))::

    δA = ( W0 + (ω, p)·ω + [ω̇, p] − ω²·p ,  δe ) + ( (ω, e)·ω − [ω̇, e] − ω²·e ,  δp )

and bounding each term by norms with ``|p| = v`` gives the guaranteed estimate::

    (10)  |δA| ≤ ( |W0| + 2·v·ω² + v·|ω̇| ) · √2 · ε  +  ( 2·ω² + |ω̇| ) · η

:func:`installation_coefficients` returns the two coefficients of (10) for a motion envelope
and lever arm; (10) also bounds the exact, nonlinear change of the reading (the difference of
(1) for the real and the nominal accelerometer), see tests/test_installation.py.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .array import AccelerometerArray
from .envelope import MotionEnvelope
from .errors import InputError
from .readings import Motion
from .validation import non_negative, positive

BOUNDS = ("paper",)
"""Installation-bound grades; ``paper`` is (10) as printed."""

DEFAULT_BOUND = "paper"


@dataclass(frozen=True)
class InstallationCoefficients:
    """The coefficients of ε and η in an installation bound ``|δA| ≤ c_ε·ε + c_η·η``."""

    misalignment_coeff_m_s2_per_rad: float
    position_coeff_per_s2: float
    bound: str

    def reading_error(self, misalignment_tol, position_tol):
        """The bound on |δA| (m/s²) for residual misalignment ε (rad) and position error η (m)."""
        return (self.misalignment_coeff_m_s2_per_rad * non_negative(misalignment_tol,
                                                                    "misalignment_tol")
                + self.position_coeff_per_s2 * non_negative(position_tol, "position_tol"))


def installation_coefficients(envelope: MotionEnvelope, lever_arm,
                              bound: str = DEFAULT_BOUND) -> InstallationCoefficients:
    """The coefficients of ε and η in (10) for ``envelope`` and lever arm ``v`` (m).

    ``c_ε = (|W0| + 2·v·ω² + v·|ω̇|)·√2``,  ``c_η = 2·ω² + |ω̇|``, with the envelope's largest
    specific force |W0| (m/s²), rate ω (rad/s) and angular acceleration |ω̇| (rad/s²).
    """
    if bound not in BOUNDS:
        raise InputError("bound", f"one of {', '.join(BOUNDS)}", bound)
    v = positive(lever_arm, "lever_arm")
    omega_sq = envelope.omega_max**2
    return InstallationCoefficients(
        misalignment_coeff_m_s2_per_rad=(envelope.specific_force + 2.0 * v * omega_sq
                                         + v * envelope.angular_accel) * np.sqrt(2.0),
        position_coeff_per_s2=2.0 * omega_sq + envelope.angular_accel,
        bound=bound,
    )


def axis_change_first_order(array: AccelerometerArray, lam_errors, mu_errors) -> np.ndarray:
    """``δe`` to first order in δλ, δμ (paper, after (9)), shape of ``array.axes``.

    ``δe = (cos λ·cos μ·δλ − sin λ·sin μ·δμ, −sin λ·δλ, cos λ·sin μ·δλ + sin λ·cos μ·δμ)``
    """
    lam, mu = array.angles()
    dl, dm = np.asarray(lam_errors, dtype=float), np.asarray(mu_errors, dtype=float)
    return np.stack([
        np.cos(lam) * np.cos(mu) * dl - np.sin(lam) * np.sin(mu) * dm,
        -np.sin(lam) * dl,
        np.cos(lam) * np.sin(mu) * dl + np.sin(lam) * np.cos(mu) * dm,
    ], axis=-1)


def reading_change_first_order(array: AccelerometerArray, motion: Motion, position_errors,
                               lam_errors, mu_errors) -> np.ndarray:
    """The first-order change δA (N, n) of every reading caused by installation errors.

    The errors are those of :meth:`AccelerometerArray.perturbed`: one unit's (n, 3) and (n,),
    or one unit per motion state, (N, n, 3) and (N, n).

    ``(W0 + (ω,p)·ω + [ω̇,p] − ω²·p, δe) + ((ω,e)·ω − [ω̇,e] − ω²·e, δp)`` per accelerometer.
    """
    p, e = array.positions, array.axes
    de = axis_change_first_order(array, lam_errors, mu_errors)
    dp = np.asarray(position_errors, dtype=float)
    w = motion.omega[:, None, :]
    wdot = motion.angular_accel[:, None, :]
    w_sq = np.sum(motion.omega**2, axis=1)[:, None, None]
    force_at_p = (motion.specific_force[:, None, :] + np.sum(w * p, -1, keepdims=True) * w
                  + np.cross(wdot, p) - w_sq * p)
    gradient = np.sum(w * e, -1, keepdims=True) * w - np.cross(wdot, e) - w_sq * e
    return np.sum(force_at_p * de, axis=-1) + np.sum(gradient * dp, axis=-1)
