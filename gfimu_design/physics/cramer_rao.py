"""The Cramér–Rao bound of the rate an array's readings carry, and how near an estimator gets.

Readings (1) with independent noise of standard deviation σ on every accelerometer carry the
Fisher information ``J = MᵀM/σ²`` on the unknowns θ = (W0, [ω̇,] ω), M the derivative of the
readings: ``e_i`` for W0, ``p_i × e_i`` for ω̇ (an unknown only where the envelope allows an
angular acceleration; a steady envelope knows it is 0) and, for the rate,

    ∂A_i/∂ω = (ω, p_i)·e_i + (e_i, ω)·p_i − 2(e_i, p_i)·ω

(the derivative of ``(ω, e)(ω, p) − (p, e)ω²`` in (1)). No unbiased estimator of ω_j has a
smaller variance than ``(J⁻¹)_jj`` (the single-sample bound; W0 and ω̇ are nuisances). The
bound scales exactly as σ/(v·|ω|), so it is stated in those units for a unit-size layout and
a unit rate direction u: :func:`rate_bound`.

What the geometry allows (a proof in the docstring of :data:`ATTAINABLE_FACTOR`): every
array of N accelerometers within v of O has, at some rate direction, a component whose bound
is at least ``sqrt(31/(12N))``, 1.31× the "isotropic" figure ``sqrt(3/(2N))``
(:func:`isotropic_bound`). Triads at the vertices of a regular solid reach ``sqrt(9/(2N))``
(tetrahedron 0.612 for N = 12), twelve radial accelerometers at an icosahedron's vertices
``sqrt(15/(4N))`` = 0.559.

The tool's estimator (least squares on the products ω_jω_k, :mod:`.estimator`) errs by
``δω_j = (g_j, δA)/(2ω_j)`` to first order: variance ``σ²‖g_j‖²/(4ω_j²)``
(:func:`least_squares_deviation`), unbounded where ω_j → 0. :func:`gauss_newton` estimates θ
on the full nonlinear model, the estimator that attains the bound (Skog et al. 2016).

What a sheet pays is the worst over the effective region |ω_j| ≥ ω*, not the variance at a
direction: there :func:`full_model_gains` finds the full-model estimator's worst-case gain
larger than least squares' (the nine 1.08×, the tetrahedron 1.03×) and its noise at most
1.5 % and 6 % smaller, so an estimator option would not loosen a worst-case sheet.
:func:`least_rate_error_gain` is what no array in a housing beats in that gain.
"""

from __future__ import annotations

import numpy as np

from .array import AccelerometerArray
from .estimator import SQUARES, LeastSquaresEstimator
from .housing import Housing

DIRECTIONS = 500
"""Rate directions a bound is taken over: a Fibonacci lattice of the sphere (near uniform)."""
SINGULAR_RCOND = 1e-12
"""A direction whose information matrix has a condition number above 1/SINGULAR_RCOND gives
no bound (an unbounded direction): the rate is not identifiable from the readings there."""
ATTAINABLE_FACTOR = float(np.sqrt(31.0 / 18.0))
"""No array beats ``ATTAINABLE_FACTOR · sqrt(3/(2N))`` in its worst rate direction (1.312).

Proof, in units v = |ω| = σ = 1. At rate direction u the rate's information from one
accelerometer (p, e), |p| ≤ 1, is ``g gᵀ`` with ``g = (u,p)e + (e,u)p − 2(e,p)u``. Along u,
``(g, u) = −2(e, p_⊥)``, so ``J_uu ≤ 4N``. Across u, averaged over uniform directions,
``E|g|² − E(g,u)² = 6|p|²/15 + 2(e,p)²/15 ≤ 8/15`` (moments of the sphere), so at some u the
two across-u entries sum to at most ``8N/15``. The nuisances only lower J. As
``(J⁻¹)_ii ≥ 1/J_ii`` in every basis, ``tr J⁻¹ ≥ 1/(4N) + 4/(8N/15) = 31/(4N)`` there, and
the largest component's variance is at least a third of it: ``31/(12N)``."""


def sphere_directions(count: int = DIRECTIONS) -> np.ndarray:
    """``count`` unit vectors (count, 3) of the Fibonacci lattice: near-uniform rate directions."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    azimuth = np.pi * (1.0 + np.sqrt(5.0)) * k
    ring = np.sqrt(1.0 - z * z)
    return np.stack([ring * np.cos(azimuth), ring * np.sin(azimuth), z], axis=-1)


def rate_sensitivity(array: AccelerometerArray, directions: np.ndarray) -> np.ndarray:
    """``∂A_i/∂ω`` at unit rates ``directions`` (m, 3): (m, n, 3) (module docstring)."""
    p, e, u = array.positions, array.axes, np.asarray(directions, dtype=float)[:, None, :]
    along_p = np.sum(u * p, -1, keepdims=True)
    along_e = np.sum(u * e, -1, keepdims=True)
    return along_p * e + along_e * p - 2.0 * np.sum(e * p, -1)[:, None] * u


def nuisance_columns(array: AccelerometerArray, angular_accel_unknown: bool) -> np.ndarray:
    """The readings' derivative (n, 3 or 6) in W0 (``e_i``) and, where unknown, ω̇
    (``p_i × e_i``): the linear part of the full model."""
    return np.concatenate([array.axes] + ([np.cross(array.positions, array.axes)]
                                          if angular_accel_unknown else []), -1)


def jacobian(array: AccelerometerArray, rates: np.ndarray,
             angular_accel_unknown: bool) -> np.ndarray:
    """M (m, n, q): the readings' derivative in θ = (W0, [ω̇,] ω) at each of ``rates`` (m, 3),
    q = 6 or 9."""
    fixed = nuisance_columns(array, angular_accel_unknown)
    return np.concatenate([np.broadcast_to(fixed, (len(rates), *fixed.shape)),
                           rate_sensitivity(array, rates)], -1)


def information(array: AccelerometerArray, directions: np.ndarray,
                angular_accel_unknown: bool) -> np.ndarray:
    """``MᵀM`` (m, q, q) at each unit rate direction, θ = (W0, [ω̇,] ω), q = 6 or 9."""
    m = jacobian(array, directions, angular_accel_unknown)
    return np.einsum("mni,mnj->mij", m, m)


def rate_covariance(array: AccelerometerArray, directions: np.ndarray | None = None,
                    angular_accel_unknown: bool = False) -> np.ndarray:
    """The bound's covariance of the rate (m, 3, 3), the rate block of ``J⁻¹``, in units
    σ²/(v²·|ω|²) (the array's layout at unit size); ``inf`` throughout in a direction whose
    information is singular (:data:`SINGULAR_RCOND`): the rate is not identifiable there."""
    directions = sphere_directions() if directions is None else directions
    fisher = information(array.layout(), directions, angular_accel_unknown)
    singular = np.linalg.svd(fisher, compute_uv=False)
    bounded = singular[:, -1] > SINGULAR_RCOND * singular[:, 0]
    covariance = np.full((len(directions), 3, 3), np.inf)
    if np.any(bounded):
        covariance[bounded] = np.linalg.inv(fisher[bounded])[:, -3:, -3:]
    return covariance


def rate_bound(array: AccelerometerArray, directions: np.ndarray | None = None,
               angular_accel_unknown: bool = False) -> np.ndarray:
    """The single-sample bound on each rate component (m, 3), in units σ/(v·|ω|);
    ``inf`` in a direction where the rate is not identifiable."""
    covariance = rate_covariance(array, directions, angular_accel_unknown)
    return np.sqrt(np.diagonal(covariance, axis1=1, axis2=2))


def largest_bound(array: AccelerometerArray, directions: np.ndarray | None = None,
                  angular_accel_unknown: bool = False) -> float:
    """The bound's largest standard deviation in any direction of the rate (the square root
    of the rate covariance's largest eigenvalue) at the worst of ``directions``, in units
    σ/(v·|ω|); ``inf`` where the rate is not identifiable in one of them."""
    covariance = rate_covariance(array, directions, angular_accel_unknown)
    if not np.all(np.isfinite(covariance)):
        return float("inf")
    return float(np.sqrt(np.max(np.linalg.eigvalsh(covariance)[:, -1])))


def worst_bound(array: AccelerometerArray, directions: np.ndarray | None = None,
                angular_accel_unknown: bool = False) -> float:
    """The largest component bound over the rate directions: the worst-direction figure."""
    return float(np.max(rate_bound(array, directions, angular_accel_unknown)))


def isotropic_bound(count: int) -> float:
    """``sqrt(3/(2N))``: the component bound if N accelerometers' information were spread
    evenly (two units each, in units v²|ω|²/σ²) over the three components."""
    return float(np.sqrt(3.0 / (2.0 * count)))


def attainable_bound(count: int) -> float:
    """What no array of ``count`` accelerometers beats in its worst direction
    (:data:`ATTAINABLE_FACTOR` times :func:`isotropic_bound`)."""
    return ATTAINABLE_FACTOR * isotropic_bound(count)


def least_squares_deviation(array: AccelerometerArray, directions: np.ndarray) -> np.ndarray:
    """The tool's estimator's first-order standard deviation per component (m, 3), same
    units: ``‖g_j‖₂/(2|u_j|)`` (``inf`` where a component vanishes)."""
    rows = LeastSquaresEstimator.for_array(array.layout()).rows[SQUARES]
    norms = np.linalg.norm(rows, axis=1)
    with np.errstate(divide="ignore"):
        return norms / (2.0 * np.abs(np.asarray(directions, dtype=float)))


def full_model_gains(array: AccelerometerArray, angular_accel_unknown: bool = False,
                     directions: np.ndarray | None = None, norm: float = 1) -> np.ndarray:
    """The first-order gain (3,) of the estimator of the full model (1) — Gauss–Newton on
    (W0, [ω̇,] ω), which attains the bound — over the effective region |ω_j| ≥ ω*, in the
    units of :meth:`~.estimator.LeastSquaresEstimator.rate_error_gains` (1/m): the worst
    ``|u_j|·‖R_j(u)‖`` over the rate directions u, R = M⁺ at the unit rate u.

    Its linearised error at the rate ω = |ω|u is ``δω = R(u)·δA/|ω|``; with |ω_j| ≥ ω* the
    worst |ω| is ω*/|u_j|, so ``|δω_j| ≤ |u_j|·‖R_j(u)‖₁·ΔA/ω*`` where every reading errs by at
    most ΔA (``norm`` 1, the worst-case grades), and its standard deviation is
    ``|u_j|·‖R_j(u)‖₂·σ/ω*`` (``norm`` 2). The least-squares estimator's are ``‖g_j‖₁/2`` and
    ``‖g_j‖₂/2`` at every direction: whichever is smaller over the region is the estimator a
    sheet would rather be certified for (the lattice's worst is a lower estimate of the
    region's, which only favours this one)."""
    directions = sphere_directions() if directions is None else directions
    rows = np.linalg.pinv(jacobian(array, directions, angular_accel_unknown))[:, -3:, :]
    return np.max(np.abs(directions) * np.linalg.norm(rows, ord=norm, axis=-1), axis=0)


def least_rate_error_gain(housing: Housing, radial: bool) -> float:
    """What no array inside ``housing`` beats in the tool's first-order rate-error gain
    (:meth:`~.estimator.LeastSquaresEstimator.rate_error_gains`, ‖g_j‖₁/2, 1/m), for every
    component, any count and any axes (``radial``: every axis along its position).

    Proof. The readings' centripetal part is ``⟨S, A_i⟩``, S = ωωᵀ and
    ``A_i = sym(e_i p_iᵀ) − (e_i, p_i)·I``; an estimate ``Σ d_i A_i`` of ω_j² that is exact at
    every rate has ``Σ d_i A_i = E_jj`` (W0 and ω̇ only add constraints). For a symmetric Z and
    ``Y = Z − tr(Z)/2·I``, ``⟨Y, A_i⟩ = e_iᵀZp_i`` and ``Y_jj = ⟨Y, E_jj⟩ = Σ d_i e_iᵀZp_i``,
    so ``‖d‖₁ ≥ (Z_jj − tr Z/2) / max |eᵀZp|`` over the housing's points p and unit e. With
    Z diagonal, −1 off j: a box of half-edges h_k (a cube) gives ``‖d‖₁ ≥ sqrt(Σ 1/h_k²)/2``
    (√3/(2h) in a cube, Cauchy–Schwarz on Z_kk ∝ 1/h_k²); a sphere of radius R gives 3/(2R),
    which the six-unit and the nine attain. Radial axes in a cube of half-edge h, with
    ``|eᵀZe|·h/‖e‖∞ ≤ 1`` and Z_jj = 1, Z_kk = −1/√2: ``(1/2 + 1/√2)/h``, attained without W0
    by a face centre and the two edge midpoints across it; radial ones in a box take the box's
    bound for any axes."""
    half = housing.half_extents
    if housing.shape == "sphere":
        least = 1.5 / housing.size_m
    elif radial and housing.shape == "cube":
        least = (0.5 + np.sqrt(0.5)) / half[0]
    else:
        least = 0.5 * float(np.sqrt(np.sum(1.0 / half**2)))
    return least / 2.0


def gauss_newton(array: AccelerometerArray, readings: np.ndarray, start: np.ndarray,
                 angular_accel_unknown: bool = False, iterations: int = 8) -> np.ndarray:
    """The rate (N, 3) that fits readings (N, n) best in the full model (1), by Gauss–Newton
    from ``start`` (N, 3; e.g. the least-squares estimate, whose sign convention it keeps).
    W0 (and ω̇ where unknown) are fitted with it, linear; ω̇ is 0 otherwise."""
    p, e = array.positions, array.axes
    fixed = nuisance_columns(array, angular_accel_unknown)
    omega = np.array(start, dtype=float)
    linear = np.zeros((len(omega), fixed.shape[1]))
    for _ in range(iterations):
        centripetal = (omega @ e.T) * (omega @ p.T) - np.sum(p * e, -1) * np.sum(
            omega**2, -1, keepdims=True)
        residual = readings - linear @ fixed.T - centripetal
        jac = jacobian(array, omega, angular_accel_unknown)
        normal = np.einsum("mni,mnj->mij", jac, jac)
        step = np.linalg.solve(normal, np.einsum("mni,mn->mi", jac, residual)[..., None])[..., 0]
        linear, omega = linear + step[:, :-3], omega + step[:, -3:]
    return omega


PLANE_SAMPLES = 64
"""Directions tried in each coordinate plane ω_j = 0 by :func:`unbounded_directions`."""


def unbounded_directions(array: AccelerometerArray, angular_accel_unknown: bool = False,
                         directions: np.ndarray | None = None) -> list[str]:
    """Where the readings cannot resolve the rate (no finite bound), in words: each
    coordinate plane ω_j = 0 where every direction tried in it is unbounded (the six-unit's
    three: det J ∝ ω_xω_yω_z), then any other lattice direction that is, e.g.
    ``["ω_x = 0", "ω_y = 0", "ω_z = 0"]``; empty where every direction is bounded."""
    angle = np.linspace(0.0, np.pi, PLANE_SAMPLES, endpoint=False)
    named, planes = [], []
    for j, axis in enumerate("xyz"):
        ring = np.zeros((PLANE_SAMPLES, 3))
        ring[:, (j + 1) % 3], ring[:, (j + 2) % 3] = np.cos(angle), np.sin(angle)
        if np.all(np.isinf(rate_bound(array, ring, angular_accel_unknown)[:, 0])):
            named.append(f"ω_{axis} = 0")
            planes.append(j)
    lattice = sphere_directions() if directions is None else directions
    lost = np.any(np.isinf(rate_bound(array, lattice, angular_accel_unknown)), axis=1)
    for u in lattice[lost]:
        if not any(abs(u[j]) < 1e-6 for j in planes):
            named.append("ω ∥ (" + ", ".join(f"{c:.3f}" for c in u) + ")")
    return named


def rate_directions(array: AccelerometerArray, unknown: bool) -> str:
    """The rates a sheet of ``array`` covers, in words, and the directions it cannot resolve
    (:func:`unbounded_directions`)."""
    covered = ("each component ω_j within Δω* wherever |ω_j| ≥ ω* and |ω| ≤ ω max (the "
               "estimator's error grows as 1/|ω_j| below ω*)")
    lost = unbounded_directions(array, unknown)
    if not lost:
        return covered + "; the readings resolve the rate in every direction"
    return covered + "; the readings cannot resolve the rate where " + ", ".join(lost)
