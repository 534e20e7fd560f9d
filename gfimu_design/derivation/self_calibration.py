"""A built unit calibrated from its own recording (issue 40 item 1): each accelerometer's
bias, scale factor, real sensing axis and real position, each with its standard deviation.

**Static poses** (the unit at rest in K orientations). A reading is ``y_ik = m_i·g_k + b_i +
noise``: m_i = s_i·a_i the accelerometer's scale factor times its real axis, b_i its bias,
g_k gravity in the unit's frame at pose k, of known magnitude and unknown direction (the
multi-position method). Alternating least squares: each pose's g_k from every accelerometer
(then set to the known magnitude), each accelerometer's (m_i, b_i) from every pose, until
nothing moves by more than STATIC_TOL. The frame is fixed as the rotation that best maps the
estimated axes onto the nominal ones (Kabsch): a real unit's axes are known only to it.
Each accelerometer's covariance is its least-squares one, σ_i²·(XᵀX)⁻¹ with σ_i from its own
residuals over the poses (X = [g_kᵀ 1]); the poses' directions are taken as known (every
accelerometer determines them together, 24 at a time).

**Positions** (a rotating phase with a reference rate ω(t) from gyroscopes, not saturated).
A rigid body's specific force at p is ``f(0) + ω×(ω×p) + ω̇×p = f(0) + K(t)·p``, so
``y_i − b_i = m_iᵀ f(0) + m_iᵀ K(t) p_i``. With M the stacked m_iᵀ, the projector
``P = I − M M⁺`` removes f(0) at every sample alike, leaving a linear least squares in the
positions: ``P (y_t − b) = P D_t p``, D_t the block rows m_iᵀK(t). A common translation of
every position is not observable (it is absorbed in f(0)): the minimum-norm solution keeps
the nominal centroid. ω̇ is the central difference of ω (samples where it exceeds
ALPHA_MAX_RAD_S2 are left out). The covariance is the least squares' σ²·(AᵀA)⁺ with σ from
the residuals, inflated by their correlation time (rigid_motion.inflation: neighbouring samples
of a hand-rotated phase are not independent). Positions are taken only where the phase fits
a rigid body (RIGID_RESIDUAL_M_S2).

**The gyroscopes' frame.** The static fit fixes the accelerometers' frame; the gyroscopes'
is their own, turned from it by a small rotation R (a board's IMUs are not aligned to the
arcsecond, and the accelerometers' frame is only the best fit of their real axes to the
nominal ones). The rate the accelerometers feel is ``R·ω_gyro``, so R's rotation vector is
estimated with the positions, by Gauss–Newton (the model is linear in the positions; in the
turn, ω → ω + δ×ω and ω̇ → ω̇ + δ×ω̇ for a small step δ), and the positions' covariance is
their marginal one with R unknown. Without it, in simulation where the real axes turn about
2 mrad from nominal as a whole, the positions' errors were 1.4 times their stated σ.

**Without gyroscopes** the positions come from the samples of no still pose, every sample's
rate fitted with them (:func:`gfimu_design.derivation.rigid_motion.positions_without_rate`);
the array's overall size is then not in the recording and stays nominal (the output says
so), and there is no turn between frames to estimate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .rigid_motion import ROTATING_FIT_RAD_S, inflation, positions_without_rate

STATIC_TOL = 1e-10
MAX_ITERATIONS = 500
STILL_RATE_RAD_S = 0.05
"""A sample is still where the reference rate is below this (3 °/s, the recordings' static
phase) — or, without gyroscopes, where the readings' 1 s spread is below STILL_SPREAD."""
STILL_SPREAD_M_S2 = 0.2
STILL_WINDOW_S = 1.0
MIN_POSE_S = 4.0
"""The shortest still run taken as a pose (trimmed by POSE_TRIM_S at each end)."""
POSE_TRIM_S = 1.0
MIN_POSES = 9
MIN_ROTATING_S = 5.0
ROTATING_RATE_RAD_S = 1.0
"""A sample is rotating where the reference rate exceeds this (and no gyroscope saturates)."""
ALPHA_MAX_RAD_S2 = 200.0
"""Rotating samples whose |ω̇| (the central difference of the reference rate) exceeds this
are left out: at 62.5 Hz a hand's 1000 rad/s² changes ω by 16 rad/s between samples, and
the difference quotient no longer gives the ω̇ the accelerometers felt."""
FRAME_ITERATIONS = 10
FRAME_TOL_RAD = 1e-10
POSITION_TOL_M = 1e-12
"""Gauss–Newton on the positions and the reference frame's turn stops when its step is
below these (it is linear in the positions: three or four steps)."""
RIGID_RESIDUAL_M_S2 = 0.2
"""The largest rms residual of the rotating phase at which its positions are taken (about
five times the shared recordings' noise): above it the phase does not fit a rigid body at
the recording's rate, and its positions would be the fit's artefacts."""


@dataclass
class StaticFit:
    """The static poses' solution: m (n, 3), b (n,), gravity per pose (K, 3), covariances
    (n, 4, 4) of (m_i, b_i), and the residuals (K, n)."""

    m: np.ndarray
    b: np.ndarray
    gravity: np.ndarray
    covariance: np.ndarray
    residuals: np.ndarray


def still_runs(t: np.ndarray, readings: np.ndarray, rate: np.ndarray | None) -> list[slice]:
    """The poses of a recording: runs of still samples of at least MIN_POSE_S, each trimmed
    by POSE_TRIM_S at both ends (module constants)."""
    dt = float(np.median(np.diff(t)))
    window = max(int(round(STILL_WINDOW_S / dt)), 2)
    if rate is not None:
        still = np.linalg.norm(rate, axis=1) < STILL_RATE_RAD_S
    else:
        kernel = np.ones(window) / window
        mean = np.apply_along_axis(np.convolve, 0, readings, kernel, "same")
        square = np.apply_along_axis(np.convolve, 0, readings**2, kernel, "same")
        still = np.sqrt(np.maximum(square - mean**2, 0)).max(axis=1) < STILL_SPREAD_M_S2
    edges = np.flatnonzero(np.diff(np.concatenate([[0], still.astype(int), [0]])))
    trim = int(round(POSE_TRIM_S / dt))
    return [slice(start + trim, stop - trim) for start, stop in zip(edges[::2], edges[1::2])
            if (stop - start) * dt >= MIN_POSE_S]


def _kabsch(estimated: np.ndarray, nominal: np.ndarray) -> np.ndarray:
    """The rotation R minimising Σ |R·e_i − n_i|² over unit rows e_i, n_i."""
    u, _, vt = np.linalg.svd(nominal.T @ estimated)
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def static_fit(means: np.ndarray, nominal_axes: np.ndarray, gravity_m_s2: float) -> StaticFit:
    """The multi-position solution of the pose means (K, n) (module docstring)."""
    poses, n = means.shape
    m, b = nominal_axes.astype(float).copy(), np.zeros(n)
    for _ in range(MAX_ITERATIONS):
        g = np.linalg.lstsq(m, (means - b).T, rcond=None)[0].T
        g *= gravity_m_s2 / np.linalg.norm(g, axis=1, keepdims=True)
        x = np.column_stack([g, np.ones(poses)])
        solution = np.linalg.lstsq(x, means, rcond=None)[0]  # (4, n)
        moved = max(np.abs(solution[:3].T - m).max(), np.abs(solution[3] - b).max())
        m, b = solution[:3].T, solution[3]
        if moved < STATIC_TOL:
            break
    rotation = _kabsch(m / np.linalg.norm(m, axis=1, keepdims=True), nominal_axes)
    m, g = m @ rotation.T, g @ rotation.T
    residuals = means - g @ m.T - b
    return StaticFit(m, b, g, static_covariance(m, g, residuals), residuals)


def static_covariance(m: np.ndarray, g: np.ndarray, residuals: np.ndarray | None = None,
                      variance: np.ndarray | None = None) -> np.ndarray:
    """The covariance (n, 4, 4) of each (m_i, b_i) from the joint least squares of every
    accelerometer's m_i, b_i and every pose's direction (two angles each): σ_i² of each pose
    mean from each accelerometer's residuals (the degrees of freedom shared), or as given
    (``variance``, (n,): a plan's), (JᵀWJ)⁺ (the frame's three rotations, not observable,
    left out as the minimum-norm solution leaves them)."""
    poses, n = len(g), len(m)
    if variance is None:
        assert residuals is not None, "residuals or a variance"
        dof = poses * n - 4 * n - 2 * poses + 3
        variance = np.sum(residuals**2, axis=0) / max(dof, 1) * n
    jacobian = np.zeros((poses, n, 4 * n + 2 * poses))
    for i in range(n):
        jacobian[:, i, 4 * i:4 * i + 3] = g
        jacobian[:, i, 4 * i + 3] = 1.0
    for k in range(poses):
        tangent = np.linalg.svd(g[k][None, :])[2][1:]  # two directions across g_k
        jacobian[k, :, 4 * n + 2 * k:4 * n + 2 * k + 2] = m @ tangent.T * np.linalg.norm(g[k])
    weighted = (jacobian / np.sqrt(variance)[None, :, None]).reshape(poses * n, -1)
    full = np.linalg.pinv(weighted.T @ weighted, rcond=1e-12, hermitian=True)
    return np.array([full[4 * i:4 * i + 4, 4 * i:4 * i + 4] for i in range(n)])




def _cross(v: np.ndarray) -> np.ndarray:
    """[v]× for each row of v (T, 3) -> (T, 3, 3)."""
    zero = np.zeros(len(v))
    return np.stack([np.stack([zero, -v[:, 2], v[:, 1]], -1),
                     np.stack([v[:, 2], zero, -v[:, 0]], -1),
                     np.stack([-v[:, 1], v[:, 0], zero], -1)], 1)


def rotation_matrix(theta: np.ndarray) -> np.ndarray:
    """The rotation of rotation vector ``theta`` (rad), by Rodrigues' formula."""
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return np.eye(3)
    k = _cross((theta / angle)[None, :])[0]
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def _frame_columns(rate, alpha, p, m, projector) -> np.ndarray:
    """∂(P·[m_iᵀK(t)p_i])/∂δ_j of a small turn δ of the reference rate's frame (ω → ω + δ×ω,
    ω̇ → ω̇ + δ×ω̇), j = x, y, z: (T, n, 3)."""
    w = rate[:, None, :]
    columns = []
    for j in range(3):
        e = np.eye(3)[j]
        u, v = np.cross(e, rate)[:, None, :], np.cross(e, alpha)[:, None, :]
        change = (np.cross(u, np.cross(w, p[None])) + np.cross(w, np.cross(u, p[None]))
                  + np.cross(v, p[None]))
        columns.append(np.einsum("ic,tic->ti", m, change) @ projector.T)
    return np.stack(columns, axis=-1)


def _rows(rate, alpha, m) -> np.ndarray:
    """m_iᵀK(t), the row of each accelerometer's own position in its reading: (T, n, 3)."""
    w = _cross(rate)
    return np.einsum("ic,tcd->tid", m, w @ w + _cross(alpha))


def _normal_equations(rows, frame, projector, residual):
    """AᵀA and Aᵀr of the least squares in (positions, turn), A = [P·D, F], without
    forming A: D is block-diagonal (row i of D_t is m_iᵀK(t) in block i), F and r are
    projected already and P is a symmetric projector, so (P·D)ᵀ(P·D) has blocks
    P_ik·Σ_t rows_tiᵀrows_tk and (P·D)ᵀF, (P·D)ᵀr are Σ_t rows_tiᵀ F_ti, Σ_t rows_tiᵀ r_ti."""
    n = rows.shape[1]
    positions = (projector[:, None, :, None] * np.einsum("tia,tkb->iakb", rows, rows))
    cross = np.einsum("tia,tij->iaj", rows, frame).reshape(3 * n, 3)
    normal = np.block([[positions.reshape(3 * n, 3 * n), cross],
                       [cross.T, np.einsum("tij,tik->jk", frame, frame)]])
    rhs = np.concatenate([np.einsum("tia,ti->ia", rows, residual).reshape(-1),
                          np.einsum("tij,ti->j", frame, residual)])
    return normal, rhs


def position_fit(readings: np.ndarray, rate: np.ndarray, alpha: np.ndarray, m: np.ndarray,
                 b: np.ndarray, nominal: np.ndarray):
    """The positions (n, 3) and their covariance (3n, 3n) from rotating samples ``readings``
    (T, n) with the reference ``rate`` and its derivative ``alpha`` (T, 3 each), given the
    static fit's m, b (module docstring), with the rotation vector (3,) from the reference's
    frame to the accelerometers' and its covariance (3, 3); also the residuals' rms (m/s²)."""
    samples, n = readings.shape
    projector = np.eye(n) - m @ np.linalg.pinv(m)
    target = (readings - b) @ projector.T
    positions, turn = nominal.astype(float).copy(), np.eye(3)
    null = np.kron(np.ones((n, 1)), np.eye(3)) / np.sqrt(n)  # the common translation
    for _ in range(FRAME_ITERATIONS + 1):
        w, a = rate @ turn.T, alpha @ turn.T
        rows = _rows(w, a, m)
        residual = target - np.einsum("tia,ia->ti", rows, positions) @ projector.T
        normal, rhs = _normal_equations(rows, _frame_columns(w, a, positions, m, projector),
                                        projector, residual)
        inverse = np.linalg.pinv(normal, rcond=1e-12, hermitian=True)
        step = inverse @ rhs
        if np.abs(step[3 * n:]).max() < FRAME_TOL_RAD and \
                np.abs(step[:3 * n]).max() < POSITION_TOL_M:
            break  # the residuals, and the covariance, of the solution found
        positions += (step[:3 * n] - null @ (null.T @ step[:3 * n])).reshape(n, 3)
        turn = rotation_matrix(step[3 * n:]) @ turn
    dof = max(samples * (n - 3) - (3 * n - 3) - 3, 1)
    variance = np.sum(residual**2) / dof * inflation(residual) ** 2
    covariance = variance * inverse
    return (positions, covariance[:3 * n, :3 * n], _rotation_vector(turn),
            covariance[3 * n:, 3 * n:], float(np.sqrt(np.mean(residual**2))))


def _rotation_vector(turn: np.ndarray) -> np.ndarray:
    """The rotation vector of the rotation matrix ``turn`` (small angles: its skew part)."""
    angle = np.arccos(np.clip((np.trace(turn) - 1.0) / 2.0, -1.0, 1.0))
    axis = np.array([turn[2, 1] - turn[1, 2], turn[0, 2] - turn[2, 0], turn[1, 0] - turn[0, 1]])
    return axis / 2.0 if angle < 1e-8 else axis * angle / (2.0 * np.sin(angle))


def reference_rate(gyro: np.ndarray, axes: np.ndarray, top: float):
    """The rate (T, 3) in the unit's frame from gyroscope readings (T, m) about ``axes``, by
    least squares; and which samples have a gyroscope at 99.9 % of its range ``top``."""
    rate = np.linalg.lstsq(axes, gyro.T, rcond=None)[0].T
    saturated = np.any(np.abs(gyro) >= 0.999 * top, axis=1)
    return rate, saturated


def _accelerometer(i: int, fit: StaticFit, nominal_axis: np.ndarray) -> dict:
    """One accelerometer's bias, scale factor, axis and misalignment, each with its 1σ."""
    m, cov = fit.m[i], fit.covariance[i]
    scale = float(np.linalg.norm(m))
    axis = m / scale
    across = np.eye(3) - np.outer(axis, axis)
    spread = np.linalg.eigvalsh(across @ cov[:3, :3] @ across).max()
    return {"bias_m_s2": float(fit.b[i]), "bias_m_s2_sd": float(np.sqrt(cov[3, 3])),
            "scale_factor": scale, "scale_factor_sd": float(np.sqrt(axis @ cov[:3, :3] @ axis)),
            "axis": axis.tolist(),
            "misalignment_rad": float(np.arccos(np.clip(axis @ nominal_axis, -1.0, 1.0))),
            "misalignment_rad_sd": float(np.sqrt(max(spread, 0.0)) / scale)}


def _position(i: int, positions, covariance, nominal) -> dict:
    """One accelerometer's position and its distance from nominal, each with its 1σ."""
    if positions is None:
        return {"position_m": nominal[i].tolist(), "position_m_sd": None,
                "position_error_m": None, "position_error_m_sd": None}
    cov = covariance[3 * i:3 * i + 3, 3 * i:3 * i + 3]
    error = positions[i] - nominal[i]
    distance = float(np.linalg.norm(error))
    direction = error / distance if distance > 0 else np.array([1.0, 0.0, 0.0])
    return {"position_m": positions[i].tolist(),
            "position_m_sd": np.sqrt(np.maximum(np.diag(cov), 0.0)).tolist(),
            "position_error_m": distance,
            "position_error_m_sd": float(np.sqrt(max(direction @ cov @ direction, 0.0)))}


def _rotation_checked(rotating_s: float, what: str) -> None:
    """InputError where a recording's rotating phase is shorter than MIN_ROTATING_S."""
    from ..errors import InputError

    if rotating_s < MIN_ROTATING_S:
        raise InputError("recording", f"at least {MIN_ROTATING_S:g} s of rotation {what} (the "
                                      "positions need it)", f"{rotating_s:.3g} s")


def _positions_with_rate(t, readings, rate, saturated, fit: StaticFit, nominal):
    """(positions, covariance, turn, its covariance, rotating s, residual, note) from the
    rotating samples against the reference rate (module docstring); positions None where the
    phase does not fit a rigid body."""
    alpha = np.gradient(rate, t, axis=0)
    rotating = ((np.linalg.norm(rate, axis=1) > ROTATING_RATE_RAD_S) & ~np.asarray(saturated)
                & (np.linalg.norm(alpha, axis=1) < ALPHA_MAX_RAD_S2))
    rotating_s = float(np.sum(rotating) * np.median(np.diff(t)))
    _rotation_checked(rotating_s, f"above {ROTATING_RATE_RAD_S} rad/s with no gyroscope "
                                  "saturated")
    positions, covariance, frame, frame_covariance, residual = position_fit(
        readings[rotating], rate[rotating], alpha[rotating], fit.m, fit.b, nominal)
    if residual > RIGID_RESIDUAL_M_S2:
        return (None, None, None, None, rotating_s, residual, _not_rigid(residual))
    return positions, covariance, frame, frame_covariance, rotating_s, residual, ""


def _not_rigid(residual: float) -> str:
    return (f"the rotating phase does not fit a rigid body: residual {residual:.3g} m/s² rms "
            f"(at most {RIGID_RESIDUAL_M_S2} taken); positions kept nominal")


def _positions_without_rate(t, readings, runs, fit: StaticFit, nominal):
    """The same from the samples of no still pose, with no reference rate
    (:func:`gfimu_design.derivation.rigid_motion.positions_without_rate`: the rates fitted
    with the positions, the array's overall size kept nominal); no turn between frames."""
    moving = np.ones(len(t), dtype=bool)
    for run in runs:
        moving[run] = False
    found = positions_without_rate(readings[moving], fit.m, fit.b, nominal)
    rotating_s = float(np.sum(found["used"]) * np.median(np.diff(t)))
    _rotation_checked(rotating_s, f"(|ω| above {ROTATING_FIT_RAD_S:g} rad/s, seen by the "
                                  "accelerometers)")
    residual = found["residual_rms_m_s2"]
    if residual > RIGID_RESIDUAL_M_S2:
        return (None, None, None, None, rotating_s, residual, _not_rigid(residual))
    return (found["positions"], found["covariance"], None, None, rotating_s, residual,
            "no reference rate (no gyroscopes in the unit file): positions from the "
            "accelerometers alone, the array's overall size taken as nominal (no such "
            "recording shows it)")


def calibrate(t: np.ndarray, readings: np.ndarray, unit, gyro: np.ndarray | None,
              gravity_m_s2: float) -> dict:
    """The calibration of ``unit`` (io.unit_files.Unit) from a recording: times ``t`` (T,),
    accelerometer readings (T, n) and gyroscope readings (T, m) or None (module docstring):
    ``accelerometers`` (one record each), ``gravity_m_s2``, ``residual_rms_m_s2`` (the
    static poses' after calibration), ``poses``, ``rotating_s``, the positions' fit
    residual and ``gyro_frame_rad`` (the rotation vector from the gyroscopes' frame to the
    accelerometers', with its 1σ per component; None where the positions were not taken);
    ``position_size_from_recording`` (False where the array's overall size was taken as
    nominal, with no reference rate; None where no positions were taken); each
    accelerometer's noise density at rest too (its median spread over the poses,
    one-sided: σ = N·√(f/2)); InputError where the recording cannot give them."""
    from ..errors import InputError

    nominal = unit.array
    rate = saturated = None
    if gyro is not None:
        rate, saturated = reference_rate(gyro, unit.gyro_axes, unit.gyro_range_rad_s)
    runs = still_runs(t, readings, rate)
    if len(runs) < MIN_POSES:
        raise InputError("recording", f"at least {MIN_POSES} static poses of {MIN_POSE_S:g} s or "
                                      f"more (still: rate below {STILL_RATE_RAD_S} rad/s)",
                         f"{len(runs)} poses")
    fit = static_fit(np.array([readings[run].mean(axis=0) for run in runs]), nominal.axes,
                     gravity_m_s2)
    found = (_positions_with_rate(t, readings, rate, saturated, fit, nominal.positions)
             if rate is not None else
             _positions_without_rate(t, readings, runs, fit, nominal.positions))
    positions, covariance, frame, frame_covariance, rotating_s, residual, why = found
    rate_hz = 1.0 / float(np.median(np.diff(t)))
    spread = np.median([readings[run].std(axis=0) for run in runs], axis=0)
    return {"accelerometers": [
        {"column": unit.columns[i], **_accelerometer(i, fit, nominal.axes[i]),
         **_position(i, positions, covariance, nominal.positions),
         "noise_density_m_s2_per_rthz": float(spread[i] / np.sqrt(rate_hz / 2.0))}
        for i in range(nominal.size)],
        "gravity_m_s2": gravity_m_s2,
        "residual_rms_m_s2": float(np.sqrt(np.mean(fit.residuals**2))),
        "poses": len(runs), "rotating_s": rotating_s,
        "rotating_residual_rms_m_s2": residual,
        "gyro_frame_rad": None if frame is None else frame.tolist(),
        "gyro_frame_rad_sd": None if frame_covariance is None else
        np.sqrt(np.maximum(np.diag(frame_covariance), 0.0)).tolist(),
        "positions_estimated": positions is not None,
        "position_size_from_recording": None if positions is None else rate is not None,
        "positions_note": why}
