"""Accuracy relations (3)–(7): rate error, effective region, required accelerometer accuracy.

Every relation has the form of the paper's (3), ``Δω^max = k · ΔA^max / (ω · v)``, with the
coefficient ``k`` chosen by the *convention*:

``paper``
    ``k = 3/2``, the coefficient printed in (3). Reproduces Table 1 and Figs. 4–5 as
    published. It is also a rigorous (not only first-order) bound on the error of the
    estimator (2): with the worst reading errors ``δ(ω_x²) = D = 3·ΔA/(2v)`` and the error
    of ``sqrt(ω² ± D)`` is at most ``D/ω`` for every ``D`` (``1 − sqrt(1 − x) ≤ x``).

``exact``
    ``k = 3/4``, the first-order worst case derived from the estimator (2) and the layout of
    Fig. 2: ``ω_x² = (s_x − s_y − s_z)/(4v)`` combines all six readings with weights ±1/(4v),
    so ``|δ(ω_x²)| ≤ 6·ΔA/(4v)``, and ``δω_x = δ(ω_x²)/(2ω_x)`` gives ``3·ΔA/(4·ω_x·v)``.
    The estimator attains it to first order
    (tests/physics/test_relations_against_simulation.py); the printed (3) is twice it. Being
    first-order, it is exceeded at second order by errors that lower the estimate of ω_x²,
    by the relative amount ≈ Δω/(2ω). The budget an allocation uses in this convention is
    therefore (7) times :func:`square_root_factor`, exact for the estimator's square root
    at any Δω*/ω* < 1; (7) itself stays the first-order figure, reported beside it.

The relative-error limit ``r`` of (5) (the paper's 50 %) is a parameter. All functions take
SI floats or numpy arrays (broadcast) and return the same.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .checks import positive

CONVENTIONS = {"paper": 1.5, "exact": 0.75}
"""Rate-error coefficient ``k`` of (3) per convention: ``Δω = k·ΔA/(ω·v)``."""

DEFAULT_CONVENTION = "paper"
DEFAULT_RELATIVE_ERROR = 0.5


def rate_error_coefficient(convention: str = DEFAULT_CONVENTION) -> float:
    """The coefficient ``k`` of (3) for ``convention`` (``paper`` 3/2, ``exact`` 3/4)."""
    try:
        return CONVENTIONS[convention]
    except (KeyError, TypeError):
        raise InputError("convention", f"one of {', '.join(CONVENTIONS)}", convention) from None


def rate_error_max(accel_error, omega, lever_arm, convention=DEFAULT_CONVENTION):
    """(3): the worst-case error (rad/s) of a rate component ``ω`` (rad/s) ≠ 0.

    ``accel_error`` is ΔA^max (m/s²), ``lever_arm`` is v (m).
    """
    k = rate_error_coefficient(convention)
    return k * positive(accel_error, "accel_error") / (
        positive(omega, "omega") * positive(lever_arm, "lever_arm"))


def omega_threshold(accel_error, lever_arm, rate_error, convention=DEFAULT_CONVENTION):
    """(4): the rate (rad/s) above which ``Δω^max ≤ Δω*`` (``rate_error``, rad/s) holds."""
    k = rate_error_coefficient(convention)
    return k * positive(accel_error, "accel_error") / (
        positive(lever_arm, "lever_arm") * positive(rate_error, "rate_error"))


def region_lower_boundary(rate_error, accel_error, lever_arm,
                          relative_error=DEFAULT_RELATIVE_ERROR, convention=DEFAULT_CONVENTION):
    """(5): ``Ω'(Δω*) = max(k·ΔA/(v·Δω*), Δω*/r)``, the lowest rate measured within Δω*.

    The paper's ``2·Δω*`` is ``Δω*/r`` with ``r = 0.5``: the estimate is useful only where
    its relative error ``Δω*/ω`` is at most ``r``. Rates above the boundary form the
    effective region of Fig. 3.
    """
    r = positive(relative_error, "relative_error")
    return np.maximum(omega_threshold(accel_error, lever_arm, rate_error, convention),
                      positive(rate_error, "rate_error") / r)


def optimal_rate_error(accel_error, lever_arm, relative_error=DEFAULT_RELATIVE_ERROR,
                       convention=DEFAULT_CONVENTION):
    """(6): ``Δω** = sqrt(r·k·ΔA/v)``, where both terms of (5) are equal (rad/s).

    For the paper (r = 1/2, k = 3/2): ``sqrt(3·ΔA^max/(4v))``.
    """
    k = rate_error_coefficient(convention)
    r = positive(relative_error, "relative_error")
    return np.sqrt(r * k * positive(accel_error, "accel_error") / positive(lever_arm, "lever_arm"))


def omega_minmin(accel_error, lever_arm, relative_error=DEFAULT_RELATIVE_ERROR,
                 convention=DEFAULT_CONVENTION):
    """(6): ``Ω_minmin = Δω**/r = sqrt(k·ΔA/(r·v))``, the lowest rate measurable at all (rad/s).

    For the paper: ``2·Δω** = sqrt(3·ΔA^max/v)`` (Table 1, Fig. 4).
    """
    r = positive(relative_error, "relative_error")
    return optimal_rate_error(accel_error, lever_arm, r, convention) / r


def square_root_factor(omega_min, rate_error):
    """``1 − Δω*/(2ω*)``: what makes the ``exact`` convention's budget (7) exact.

    The estimate of ω_j is ``sqrt(ω_j² ± D)`` with ``|D| ≤ 2k·ΔA/v`` (k the exact, first-order
    coefficient). The error ``|ω_j| − sqrt(ω_j² − D)`` is the larger side and falls with
    |ω_j|, so it stays within Δω* for every |ω_j| ≥ ω* exactly when ``D ≤ Δω*·(2ω* − Δω*)``,
    i.e. ``ΔA ≤ (ω*·v·Δω*/k)·(1 − Δω*/(2ω*))`` — (7) times this factor. (The ``paper``
    coefficient, twice k, needs none: ``1 − sqrt(1 − x) ≤ x``.)
    """
    return 1.0 - positive(rate_error, "rate_error") / (2.0 * positive(omega_min, "omega_min"))


def accel_error_budget(omega_min, rate_error, lever_arm, convention=DEFAULT_CONVENTION):
    """(7): ``ΔA^maxmax = ω*·v·Δω*/k``, the largest total accelerometer error (m/s²).

    ``omega_min`` is ω*, the smallest rate at which the accuracy must hold (rad/s);
    ``rate_error`` is Δω*^max (rad/s). For the paper: ``(2/3)·ω*·v·Δω*^max`` (Fig. 5).
    """
    k = rate_error_coefficient(convention)
    return (positive(omega_min, "omega_min") * positive(lever_arm, "lever_arm")
            * positive(rate_error, "rate_error") / k)
