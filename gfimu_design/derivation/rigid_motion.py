"""A rigid body's motion, sample by sample, from its accelerometers alone: the rate ω and
its derivative ω̇ of every sample by nonlinear least squares on the reading model (1).

A rigid body's reading at accelerometer i, less its bias, is ``m_iᵀ(f(t) + K(t)·p_i)`` with
``K = ωωᵀ − |ω|²I + [ω̇]×`` (m_i its scale factor times its real axis, p_i its position, f
the specific force at the origin). The projector ``P = I − M M⁺`` (M the stacked m_iᵀ)
removes f at every sample alike, leaving six unknowns per sample, (ω, ω̇), in n − 3
equations — where the tool's linear estimator (:mod:`gfimu_design.physics.estimator`)
solves for the products ω_jω_k and ω̇ as if they were free (nine unknowns besides f).

The start: the readings are linear in K (``m_iᵀ K p_i = (m_i ⊗ p_i)·vec K``), whose
antisymmetric part is [ω̇]× and whose symmetric part less half its trace is ωωᵀ (ω up to its
sign, which no reading shows); from there Levenberg–Marquardt, each sample its own damping
(a step is taken only where it lowers that sample's residual). The covariance of each
sample's (ω, ω̇) is σ_a²·(JᵀJ)⁻¹, σ_a the readings' noise.

**Positions without a reference rate** (calibrate, where the unit has no gyroscopes): the
positions shared by every sample, with each sample's (ω, ω̇) fitted anew at every trial
(variable projection); the positions' step is the reduced Gauss–Newton one, every sample's
unknowns eliminated (the Schur complement, 3n × 3n whatever the number of samples), damped
until the fitted residual falls (Levenberg–Marquardt). What no such recording shows: a
common translation (absorbed in f) and the array's **overall size** — positions scaled by
s, ω by 1/√s and ω̇ by 1/s give the same readings; both stay as the nominal array has them,
and the covariance is σ²·S⁺ in the other directions (σ from the residuals, widened by their
correlation time as with a reference rate). On six simulated MIMU4444 units (16 poses,
40 s of rotation, 0.04 m/s² of noise) the stated σ is about 0.7 mm (0.4 mm with gyroscopes)
and the rms of (estimate − truth)/σ is 0.95 over 432 components, 99.5 % within 3σ.
"""

from __future__ import annotations

import numpy as np

ROTATING_FIT_RAD_S = 2.0
"""Samples whose |ω| is below this at the start are left out of the positions' fit without a
reference rate (ω's own derivative shrinks with it: at rest ω is not determined)."""
POSITION_ITERATIONS = 30
POSITION_TOL_M = 1e-6
"""Variable projection stops when no position moves by more than this (1 µm) in a step: a
thousandth of the σ it states on the shared board's simulated units (about 0.75 mm)."""
MOTION_ITERATIONS = 20
MOTION_RTOL = 1e-10
"""Levenberg–Marquardt steps per sample: on the shared recordings the median error against
the gyroscopes settles to 0.1 % by 15 (0.948, 0.908, 0.900, 0.899 rad/s at 5, 10, 15, 20);
they stop sooner where no sample's sum of squares falls by more than MOTION_RTOL of itself."""
DAMPING_START = 1e-3
CORRELATION_LAGS = 50


def inflation(residuals: np.ndarray) -> float:
    """How much correlated residuals (T, n) widen a least-squares σ: √(1 + 2 Σ ρ_k) over
    the first CORRELATION_LAGS lags of their mean autocorrelation (at least 1)."""
    centred = residuals - residuals.mean(axis=0)
    denominator = np.sum(centred**2)
    if denominator == 0:
        return 1.0
    rho = [np.sum(centred[k:] * centred[:-k]) / denominator
           for k in range(1, min(CORRELATION_LAGS, len(centred) - 1))]
    return float(np.sqrt(max(1.0 + 2.0 * np.sum(rho), 1.0)))


def projector_of(m: np.ndarray) -> np.ndarray:
    """P = I − M M⁺: what of the readings (n,) no specific force explains."""
    return np.eye(len(m)) - m @ np.linalg.pinv(m)


def initial_motion(target: np.ndarray, m: np.ndarray, p: np.ndarray,
                   projector: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ω, ω̇) of every sample (T, 3 each) from the projected readings ``target`` (T, n) at
    positions ``p`` (module docstring: K by linear least squares, then split)."""
    features = np.einsum("ia,ib->iab", m, p).reshape(len(m), 9)  # (m_i ⊗ p_i)
    k = np.linalg.lstsq(projector @ features, target.T, rcond=None)[0].T.reshape(-1, 3, 3)
    skew = (k - k.transpose(0, 2, 1)) / 2.0
    alpha = np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1)
    symmetric = (k + k.transpose(0, 2, 1)) / 2.0
    outer = symmetric - np.trace(symmetric, axis1=1, axis2=2)[:, None, None] / 2.0 * np.eye(3)
    values, vectors = np.linalg.eigh(outer)
    omega = vectors[:, :, -1] * np.sqrt(np.maximum(values[:, -1], 0.0))[:, None]
    return omega, alpha


def prediction(omega, alpha, m, p) -> np.ndarray:
    """m_iᵀ K(t) p_i for every sample and accelerometer (T, n)."""
    mw, pw = omega @ m.T, omega @ p.T  # (T, n): m_i·ω, p_i·ω
    return (mw * pw - np.sum(omega**2, axis=1)[:, None] * np.sum(m * p, axis=1)
            + alpha @ np.cross(p, m).T)  # (m_i·ω)(p_i·ω) − |ω|² m_i·p_i + ω̇·(p_i × m_i)


def motion_jacobian(omega, alpha, m, p, projector) -> np.ndarray:
    """The projected derivative of :func:`prediction` by each sample's (ω, ω̇): (T, n, 6).

    Accelerometer i's row by ω is ``(m_i·ω)p_i + (p_i·ω)m_i − 2(m_i·p_i)ω``, linear in ω, so
    projected it is ``G_j ω`` with ``G_j = Σ_i P_ji (p_i m_iᵀ + m_i p_iᵀ − 2 m_i·p_i I)``, the
    same for every sample; by ω̇ it is ``P·(p_i × m_i)``, constant."""
    mp = np.sum(m * p, axis=1)
    per_accelerometer = (np.einsum("ia,ib->iab", p, m) + np.einsum("ia,ib->iab", m, p)
                         - 2.0 * mp[:, None, None] * np.eye(3))
    g = np.tensordot(projector, per_accelerometer, axes=([1], [0]))  # (n, 3, 3)
    d_omega = np.tensordot(omega, g, axes=([1], [2]))  # (T, n, 3)
    d_alpha = np.broadcast_to(projector @ np.cross(p, m), d_omega.shape)
    return np.concatenate([d_omega, d_alpha], axis=2)


def motion_fit(target: np.ndarray, m: np.ndarray, p: np.ndarray, projector: np.ndarray,
               omega: np.ndarray, alpha: np.ndarray):
    """(ω, ω̇) of every sample refined from (``omega``, ``alpha``) by Levenberg–Marquardt
    on the projected readings ``target`` (T, n) (module docstring); also each sample's
    residuals (T, n) and JᵀJ (T, 6, 6) at the solution."""
    damping = np.full(len(target), DAMPING_START)
    residual = target - prediction(omega, alpha, m, p) @ projector.T
    cost = np.sum(residual**2, axis=1)
    for _ in range(MOTION_ITERATIONS):
        jacobian = motion_jacobian(omega, alpha, m, p, projector)
        transposed = jacobian.transpose(0, 2, 1)
        normal = transposed @ jacobian
        damped = normal + damping[:, None, None] * (
            np.diagonal(normal, axis1=1, axis2=2)[:, :, None] * np.eye(6))
        step = np.linalg.solve(damped, transposed @ residual[..., None])
        new_omega, new_alpha = omega + step[:, :3, 0], alpha + step[:, 3:, 0]
        new_residual = target - prediction(new_omega, new_alpha, m, p) @ projector.T
        new_cost = np.sum(new_residual**2, axis=1)
        better = new_cost < cost
        if not np.any(cost - new_cost > MOTION_RTOL * cost):
            break  # no sample's residual falls any more
        omega = np.where(better[:, None], new_omega, omega)
        alpha = np.where(better[:, None], new_alpha, alpha)
        residual = np.where(better[:, None], new_residual, residual)
        cost = np.where(better, new_cost, cost)
        damping = np.where(better, damping / 3.0, damping * 4.0)
    jacobian = motion_jacobian(omega, alpha, m, p, projector)
    return omega, alpha, residual, jacobian.transpose(0, 2, 1) @ jacobian


def rigid_rates(readings: np.ndarray, m: np.ndarray, p: np.ndarray, sigma_a: float) -> dict:
    """Every sample's ω (T, 3, up to its sign) and ω̇ from corrected ``readings`` (T, n) of
    accelerometers ``m`` at ``p``, each ω's 1σ per component (T, 3; NaN where ω is not
    determined, at rest) for readings of noise ``sigma_a``, and each sample's rms residual
    (T,) over its n projected components."""
    projector = projector_of(m)
    target = readings @ projector.T
    omega, alpha = initial_motion(target, m, p, projector)
    omega, alpha, residual, normal = motion_fit(target, m, p, projector, omega, alpha)
    determined = np.linalg.cond(normal) < 1e12  # at rest ω is not (its derivative is 0)
    covariance = np.full_like(normal, np.nan)
    covariance[determined] = sigma_a**2 * np.linalg.inv(normal[determined])
    sigma = np.sqrt(np.maximum(np.diagonal(covariance, axis1=1, axis2=2)[:, :3], 0.0))
    return {"omega": omega, "alpha": alpha, "sigma": sigma,
            "residual_rms_m_s2": np.sqrt(np.mean(residual**2, axis=1))}


def _position_jacobian(omega, alpha, m) -> np.ndarray:
    """The derivative of :func:`prediction` by each accelerometer's own position (T, n, 3):
    Kᵀm_i = (m_i·ω)ω − |ω|²m_i + m_i×ω̇ (before the projection)."""
    return ((omega @ m.T)[:, :, None] * omega[:, None, :]
            - np.sum(omega**2, axis=1)[:, None, None] * m[None]
            + np.cross(m[None], alpha[:, None, :]))


def reduced_system(target, m, p, projector, omega, alpha):
    """The positions' Gauss–Newton system with every sample's (ω, ω̇) eliminated (the Schur
    complement ``S = C − Σ_t B_tᵀA_t⁻¹B_t``, 3n × 3n whatever the number of samples) and its
    right-hand side, at a motion that fits each sample (so its own gradient is zero)."""
    samples, n = target.shape
    residual = target - prediction(omega, alpha, m, p) @ projector.T
    motion = motion_jacobian(omega, alpha, m, p, projector)
    position = _position_jacobian(omega, alpha, m)
    through = np.tensordot(motion, projector, axes=([1], [0]))  # (T, 6, n): Jₓᵀ·P
    coupling = (through[:, :, :, None] * position[:, None, :, :]).reshape(samples, 6, 3 * n)
    normal = motion.transpose(0, 2, 1) @ motion
    solved = np.linalg.solve(normal, coupling)
    flat = position.reshape(samples, 3 * n)
    own = (projector[:, None, :, None] * (flat.T @ flat).reshape(n, 3, n, 3)).reshape(3 * n,
                                                                                   3 * n)
    schur = own - coupling.reshape(-1, 3 * n).T @ solved.reshape(-1, 3 * n)
    return schur, np.einsum("tia,ti->ia", position, residual).reshape(-1), residual


def _nominal_size(p: np.ndarray, nominal: np.ndarray, omega, alpha):
    """Positions, rates and their derivatives rescaled (about the positions' centroid) to the
    nominal array's size — ``(p − nominal)·(nominal − centroid) = 0``; the readings do not
    change (p·s, ω/√s, ω̇/s)."""
    centred, nominal_centred = p - p.mean(axis=0), nominal - nominal.mean(axis=0)
    s = np.sum(nominal_centred**2) / np.sum(centred * nominal_centred)
    return centred * s + p.mean(axis=0), omega / np.sqrt(s), alpha / s


def positions_without_rate(readings: np.ndarray, m: np.ndarray, b: np.ndarray,
                           nominal: np.ndarray) -> dict:
    """The positions (n, 3) and their covariance (3n, 3n) from rotating samples ``readings``
    (T, n) with no reference rate, given the static fit's m, b: variable projection, each
    sample's (ω, ω̇) fitted (:func:`motion_fit`) at every trial of the positions' reduced
    Levenberg–Marquardt (:func:`reduced_system`, damped until a trial lowers the residual),
    the common translation and the array's overall size left as nominal (neither is in such
    a recording); the samples used (|ω| above ROTATING_FIT_RAD_S at the start) and the
    residuals' rms (m/s²)."""
    n = len(m)
    projector = projector_of(m)
    target = (readings - b) @ projector.T
    p = nominal.astype(float).copy()
    omega, alpha = initial_motion(target, m, p, projector)
    used = np.linalg.norm(omega, axis=1) > ROTATING_FIT_RAD_S
    target, omega, alpha = target[used], omega[used], alpha[used]
    omega, alpha, _, _ = motion_fit(target, m, p, projector, omega, alpha)
    schur, rhs, residual = reduced_system(target, m, p, projector, omega, alpha)
    damping = DAMPING_START
    for _ in range(POSITION_ITERATIONS):
        step = np.linalg.pinv(schur + damping * np.diag(np.diag(schur)), rcond=1e-10,
                              hermitian=True) @ rhs
        trial_p, trial_omega, trial_alpha = _nominal_size(p + step.reshape(n, 3), nominal,
                                                          omega, alpha)
        trial_omega, trial_alpha, trial_residual, _ = motion_fit(
            target, m, trial_p, projector, trial_omega, trial_alpha)
        if np.sum(trial_residual**2) >= np.sum(residual**2):
            damping *= 4.0
            continue
        p, omega, alpha, damping = trial_p, trial_omega, trial_alpha, damping / 3.0
        schur, rhs, residual = reduced_system(target, m, p, projector, omega, alpha)
        if np.abs(step).max() < POSITION_TOL_M:
            break
    dof = max(len(target) * (n - 9) - (3 * n - 4), 1)
    variance = np.sum(residual**2) / dof * inflation(residual) ** 2
    return {"positions": p, "covariance": variance * np.linalg.pinv(
                schur, rcond=1e-10, hermitian=True), "used": used,
            "residual_rms_m_s2": float(np.sqrt(np.mean(residual**2)))}
