"""Installation (residual calibration) errors (8)–(10) and their effect on a reading.

A real accelerometer sits at ``p* = p + δp`` with ``|δp| ≤ η`` (8) and senses along the axis
of angles ``λ + δλ, μ + δμ`` with ``|δλ|, |δμ| ≤ ε`` (9). To first order its reading changes by
(paper, between (9) and (10))::

    δA = ( W0 + (ω, p)·ω + [ω̇, p] − ω²·p ,  δe ) + ( (ω, e)·ω − [ω̇, e] − ω²·e ,  δp )

and bounding each term by norms with ``|p| = v`` gives the guaranteed estimate::

    (10)  |δA| ≤ ( |W0| + 2·v·ω² + v·|ω̇| ) · √2 · ε  +  ( 2·ω² + |ω̇| ) · η

(10) also bounds the exact, nonlinear change of the reading (the difference of (1) for the
real and the nominal accelerometer), see tests/physics/test_relations_against_simulation.py.

Three grades of bound, each giving the coefficients ``c_ε``, ``c_η`` of ``c_ε·ε + c_η·η``:

``paper``
    (10) as printed, with ``v = max |p_i|`` for a general array.
``tight``
    The exact maximum of each first-order term over the envelope (derived here). The ε-term
    is ``(a(p), δe)`` with ``δe`` orthogonal to ``e`` and ``|δe| ≤ √2·ε`` (``|δe|² = δλ² +
    sin²λ·δμ²``), so only the part of ``a(p)`` orthogonal to the axis counts: at most
    ``F⊥`` of :mod:`gfimu_design.physics.sensor` (for the six-unit ``|W0| + v·|ω̇| + v·ω²/2``,
    against the ``|W0| + 2·v·ω² + v·|ω̇|`` of (10), which bounds ``|ω(ω,p)|`` and ``|ω²p|``
    separately). The η-term's gradient is ``g = −[ω̇, e] + [ω, [ω, e]]``. With θ the angle
    between ω and e, ``[ω, [ω, e]]`` has the part ``−ω²·sin²θ`` along e and ``ω²·sinθ·cosθ``
    orthogonal to it, and ``[ω̇, e]`` (orthogonal to e, free in direction) adds to the
    latter: ``|g|² = ω⁴·sin²θ + |ω̇|·ω²·sin 2θ + |ω̇|²``, largest at
    ``tan 2θ = −2|ω̇|/ω²``. Hence::

        c_ε = √2·F⊥,    c_η = sqrt(ω⁴/2 + |ω̇|² + ω²·sqrt(ω⁴/4 + |ω̇|²))

    (six-unit: ``c_ε = √2·(|W0| + v|ω̇| + vω²/2)``; with ω̇ = 0, ``c_η = ω²``, half of (10)).
    Never larger than (10) (``c_η ≤ ω² + |ω̇|``); the maxima are attained (the directions
    of W0, ω and ω̇ are free and independent), so for the six-unit ``search`` approaches
    ``tight`` from below.
``joint``
    Not a coefficient: the allocation bounds the joint worst case over states and errors
    (:mod:`gfimu_design.derivation.joint_allocation`); its coefficients reported are
    ``tight``'s, the separate maxima it improves on.
``search``
    The largest coefficients found by numerical maximisation of each first-order term over
    the envelope's directions: W0 and ω̇ in closed form, the rate's direction by random starts
    and local refinement (the terms are convex in |W0|, |ω̇| and ω², so magnitudes at the
    envelope's ends suffice). A lower bound on the truth: it shows how much margin the
    guaranteed grades carry.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .array import SIX_UNIT_LAYOUT, AccelerometerArray, axis_tangents
from .checks import non_negative, positive
from .envelope import MotionEnvelope
from .grades import BOUNDS, GRADES, PAPER_BOUND
from .readings import Motion, axis_gradient, force_gradient, point_force, specific_force_at
from .sensor import Affine, force_projections

SQRT2 = float(np.sqrt(2.0))

SEARCH_SAMPLES = 2048
SEARCH_ROUNDS = 40
INSTALLATION_SEARCH_SEED = 20260101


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


def check_bound(bound: str) -> str:
    """``bound`` if it names a grade, else InputError."""
    if bound not in BOUNDS:
        raise InputError("bound", f"one of {', '.join(BOUNDS)}", bound)
    return bound


def installation_terms(layout: AccelerometerArray, envelope: MotionEnvelope, bound: str,
                       lever_arm=None) -> dict[str, Affine]:
    """``c_ε`` and ``c_η`` as :class:`~gfimu_design.physics.sensor.Affine` in the lever arm v.

    ``layout`` is the array at unit size; the envelope may hold arrays of design points.
    ``search`` is numerical and needs the lever arm; it returns its value as a constant.
    """
    omega_sq, alpha = envelope.omega_max**2, envelope.angular_accel
    figures = GRADES[check_bound(bound)].figures  # joint: tight's, reported beside its own
    if figures == "paper":
        radius = float(np.max(np.linalg.norm(layout.positions, axis=-1)))
        return {"misalignment": Affine(SQRT2 * envelope.specific_force,
                                       SQRT2 * radius * (2.0 * omega_sq + alpha)),
                "position": Affine(2.0 * omega_sq + alpha)}
    if figures == "tight":
        _, orthogonal = force_projections(layout, envelope)
        position = np.sqrt(omega_sq**2 / 2.0 + alpha**2
                           + omega_sq * np.sqrt(omega_sq**2 / 4.0 + alpha**2))
        return {"misalignment": Affine(SQRT2 * orthogonal.intercept, SQRT2 * orthogonal.slope),
                "position": Affine(position)}
    if lever_arm is None:
        raise InputError("bound", "paper or tight where the lever arm is a design variable "
                                  "(search needs a fixed lever arm)", bound)
    misalignment, position = np.vectorize(
        lambda f, w, a, v: search_coefficients(layout, MotionEnvelope(f, w, a), v))(
        envelope.specific_force, envelope.omega_max, envelope.angular_accel, lever_arm)
    return {"misalignment": Affine(misalignment), "position": Affine(position)}


def installation_coefficients(envelope: MotionEnvelope, lever_arm, bound: str = PAPER_BOUND,
                              layout: AccelerometerArray | None = None
                              ) -> InstallationCoefficients:
    """The coefficients of ε and η for ``envelope`` and lever arm ``v`` (m), grade ``bound``.

    ``paper`` is (10): ``c_ε = (|W0| + 2·v·ω² + v·|ω̇|)·√2``,  ``c_η = 2·ω² + |ω̇|``, with the
    envelope's largest specific force |W0| (m/s²), rate ω (rad/s) and angular acceleration
    |ω̇| (rad/s²). ``layout`` defaults to the six-unit of Fig. 2.
    """
    v = positive(lever_arm, "lever_arm")
    layout = SIX_UNIT_LAYOUT if layout is None else layout
    terms = installation_terms(layout, envelope, bound, v)
    return InstallationCoefficients(terms["misalignment"].at(v), terms["position"].at(v), bound)


def _unit_vectors(rng, shape):
    x = rng.normal(size=shape + (3,))
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _first_order_terms(layout, envelope, v, rate_dir):
    """Per accelerometer and rate direction (n, M): the largest ε-term per rad and η-term per m.

    Given the rate ω = Ω·``rate_dir``, the directions of W0 and ω̇ are maximised in closed
    form: the ε-term ``(a(p), δe)`` over the box |δλ|, |δμ| ≤ 1 is largest at a vertex
    ``d = t_λ ± sin λ·t_μ``, where W0 adds ``|W0|·|d|`` and ω̇ adds ``|ω̇|·|p × d|``; the
    η-term's ``−[ω̇, e]`` (orthogonal to e, free) adds ``|ω̇|`` to the orthogonal part of
    ``[ω, [ω, e]]``. Only the rate's direction is left to search.
    """
    p = v * layout.positions[:, None, :]
    e = layout.axes[:, None, :]
    omega = envelope.omega_max * rate_dir
    still = np.zeros(3)  # W0 and ω̇ are maximised in closed form below
    centripetal = point_force(still, omega, still, p)
    t_lam, t_mu, sin_lam = (x[:, None] for x in axis_tangents(layout.axes))
    eps_term = 0.0
    for sign in (1.0, -1.0):
        d = t_lam + sign * sin_lam[..., None] * t_mu
        eps_term = np.maximum(eps_term, envelope.specific_force * np.linalg.norm(d, axis=-1)
                              + envelope.angular_accel * np.linalg.norm(np.cross(p, d), axis=-1)
                              + np.abs(np.sum(centripetal * d, axis=-1)))
    turn = axis_gradient(omega, still, e)
    along = np.sum(turn * e, axis=-1)
    across = np.linalg.norm(turn - along[..., None] * e, axis=-1)
    return eps_term, np.hypot(along, across + envelope.angular_accel)


def search_coefficients(layout: AccelerometerArray, envelope: MotionEnvelope, lever_arm: float,
                        seed: int = INSTALLATION_SEARCH_SEED) -> tuple[float, float]:
    """The ``search`` grade: (c_ε, c_η) found by maximising each first-order term numerically.

    Per accelerometer, over the rate's direction (W0 and ω̇ in closed form, see
    :func:`_first_order_terms`): ``SEARCH_SAMPLES`` random directions, then ``SEARCH_ROUNDS``
    rounds of perturbing the best with a shrinking step. Run at |ω| = Ω and at ω = 0 (the
    terms are convex in ω², so one of the two ends holds the maximum).
    """
    rng = np.random.default_rng(seed)
    n = layout.size
    best = np.zeros(2)
    for rate in (envelope.omega_max, 0.0):
        env = MotionEnvelope(envelope.specific_force, rate, envelope.angular_accel)
        for which in (0, 1):
            values = _first_order_terms(layout, env, lever_arm,
                                        samples := _unit_vectors(rng, (n, SEARCH_SAMPLES)))[which]
            top = np.argmax(values, axis=1)
            current, score = samples[np.arange(n), top][:, None, :], values[np.arange(n), top]
            for step in np.geomspace(0.5, 1e-6, SEARCH_ROUNDS):
                trial = current + step * rng.normal(size=(n, 64, 3))
                trial /= np.linalg.norm(trial, axis=-1, keepdims=True)
                values = _first_order_terms(layout, env, lever_arm, trial)[which]
                top = np.argmax(values, axis=1)
                better = values[np.arange(n), top] > score
                score = np.where(better, values[np.arange(n), top], score)
                current = np.where(better[:, None, None], trial[np.arange(n), top][:, None, :],
                                   current)
            best[which] = max(best[which], float(np.max(score)))
    return float(best[0]), float(best[1])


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
    return (np.sum(specific_force_at(motion, p) * de, axis=-1)
            + np.sum(force_gradient(motion, e) * dp, axis=-1))
