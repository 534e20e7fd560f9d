"""How far one reading's errors can move it (physics/reading_change.py): the sign-aware bound
is never below the exact largest change over the error box, found by a dense search in the
exact reading model, and is that largest change to second order."""

from __future__ import annotations

import numpy as np
import pytest

from gfimu_design.physics.array import AccelerometerArray
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.joint_worst_case import JointModel, state_parts, tolerance_vector
from gfimu_design.physics.reading_change import change_bounds

TILTS = np.linspace(0.0, 1.0, 6)  # tilt angles, as fractions of ε (the rim included)
TURNS = np.linspace(0.0, 2 * np.pi, 48, endpoint=False)  # azimuths of the tilt and of c


def _frame(axes):
    """Two unit vectors (..., 3) each completing an orthonormal frame of the unit ``axes``."""
    seed = np.where(np.abs(axes[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    u = seed - np.sum(seed * axes, -1, keepdims=True) * axes
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    return u, np.cross(axes, u)


def _exact_largest(p, e, state, t, direction):
    """The largest ``direction``·(change of the reading) over the error box, by brute force
    in the exact model: the tilt (angle up to ε, any azimuth: the cone) and the direction of
    the cross-axis vector (⊥ the real axis) on grids, refined around the best point; the
    scale factor at ±s (the change is convex in it), |c| at its tolerance (convex in c), the
    position error at its best, η along ±Kᵀw (a linear function's maximum over the ball)."""
    w0, omega, alpha = state
    k = (np.outer(omega, omega) - (omega @ omega) * np.eye(3)
         + np.array([[0, -alpha[2], alpha[1]], [alpha[2], 0, -alpha[0]],
                     [-alpha[1], alpha[0], 0]]))
    force = w0 + k @ p
    u, w = _frame(e)

    def largest(thetas, azimuths, turns):
        """The best change, and its (θ, azimuth, turn), over tilts × turns × ±s."""
        theta, phi = thetas[:, None], azimuths[:, None]
        tilted = np.cos(theta) * e + np.sin(theta) * (np.cos(phi) * u + np.sin(phi) * w)
        real_u, real_w = _frame(tilted)  # (G, 3) each
        cross = t["cross_axis"] * (np.cos(turns)[None, :, None] * real_u[:, None, :]
                                   + np.sin(turns)[None, :, None] * real_w[:, None, :])
        found = []
        for scale in (-t["scale_factor"], t["scale_factor"]):
            sensing = (1 + scale) * tilted[:, None, :] + cross  # (G, C, 3)
            change = direction * ((sensing - e) @ force) + t["position"] * np.linalg.norm(
                sensing @ k, axis=-1)
            g, c = np.unravel_index(np.argmax(change), change.shape)
            found.append((float(change[g, c]), thetas[g], azimuths[g], turns[c]))
        return max(found)

    eps = t["misalignment"]
    grid_theta, grid_phi = (x.ravel() for x in np.meshgrid(TILTS * eps, TURNS))
    value, best_theta, best_phi, best_turn = largest(grid_theta, grid_phi, TURNS)
    step, turn_step = eps * (TILTS[1] - TILTS[0]), TURNS[1]
    for _ in range(3):  # zoom in: 9 × 9 tilts and 33 turns around the best, each round a
        fine = np.linspace(-1.0, 1.0, 9)  # quarter of the last one's cell
        near_theta, near_phi = (x.ravel() for x in np.meshgrid(
            np.clip(best_theta + fine * step, 0.0, eps), best_phi + fine * turn_step))
        turns = best_turn + np.linspace(-1.0, 1.0, 33) * turn_step
        value, best_theta, best_phi, best_turn = max(
            (value, best_theta, best_phi, best_turn), largest(near_theta, near_phi, turns))
        step, turn_step = step / 4, turn_step / 16
    return value


def _cases(rng, count):
    """Random units, states and tolerances, from tight to coarse (ε up to 0.05 rad, s and c
    up to 5 %, η up to a fifth of the lever arm; their common ``size``), one in five with
    the rate along the first axis (``along``)."""
    for index in range(count):
        positions = rng.normal(size=(4, 3)) * 0.05
        axes = rng.normal(size=(4, 3))
        axes /= np.linalg.norm(axes, axis=1, keepdims=True)
        omega = rng.normal(size=3) * 20
        if index % 5 == 0:  # the rate along an axis, no angular acceleration: k_e = 0
            omega = axes[0] * 20.0
            alpha = np.zeros(3)
        else:
            alpha = rng.normal(size=3) * rng.choice([0.0, 50.0])
        w0 = rng.normal(size=3) * rng.choice([0.0, 9.81])
        size = 10.0 ** rng.uniform(-5, np.log10(0.05))
        t = {"bias": 0.0, "scale_factor": size * rng.uniform(0.2, 1),
             "cross_axis": size * rng.uniform(0.2, 1), "noise_density": 0.0,
             "misalignment": size * rng.uniform(0.2, 1),
             "position": 0.2 * size * rng.uniform(0.2, 1)}  # m
        yield AccelerometerArray(positions, axes), (w0, omega, alpha), t, size, index % 5 == 0


def _bounds(array, state, t):
    model = JointModel.of(array, MotionEnvelope(10.0, 40.0, 60.0), 1.0, 0.0)
    force, turns, stiffness = state_parts(model, *(x[None, :] for x in state))
    return change_bounds(force, turns, stiffness[:, None], 1.0, tolerance_vector(t))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.slow
def test_bound_is_never_below_the_exact_largest_change(seed):
    """60 units × 4 accelerometers × both directions a seed: the dense search never exceeds
    the bound; and where the tolerances' size is below 1e-3 it comes within 3·size of it
    (relative; 2.02·size at most seen): what the bound adds is second order. Not where the
    rate lies along the axis: there the position error's first-order gain |k_e| vanishes,
    and the bound takes its coarser fallback (module docstring)."""
    rng = np.random.default_rng(seed)
    for array, state, t, size, along in _cases(rng, 60):
        lowering, raising = _bounds(array, state, t)
        for i in range(array.size):
            for direction, bound in ((-1.0, lowering[0, i]), (1.0, raising[0, i])):
                exact = _exact_largest(array.positions[i], array.axes[i], state, t,
                                       direction)
                assert exact <= bound * (1 + 1e-12) + 1e-15
                if size < 1e-3 and not (along and i == 0):
                    assert bound - exact <= 3 * size * bound


def test_the_cross_terms_keep_their_sign():
    """The same unit and state moved both ways (tolerances like those of a 30 % sheet): the
    exact largest changes differ by the second-order cross terms of position with the
    others, and the bounds differ the same way, by half to one and a half times as much (a
    symmetric bound would not differ at all)."""
    rng = np.random.default_rng(9)
    positions = rng.normal(size=(4, 3)) * 0.003
    axes = rng.normal(size=(4, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    array = AccelerometerArray(positions, axes)
    state = (np.zeros(3), np.array([20.0, 12.0, -19.0]), np.zeros(3))
    t = {"bias": 0.0, "scale_factor": 5e-3, "cross_axis": 1.3e-2, "noise_density": 0.0,
         "misalignment": 5e-3, "position": 8e-5}
    lowering, raising = _bounds(array, state, t)
    for i in range(array.size):
        exact = [_exact_largest(positions[i], axes[i], state, t, d) for d in (-1.0, 1.0)]
        assert abs(exact[1] - exact[0]) > 1e-3 * exact[0]  # the sign matters here
        assert 0.5 <= (raising[0, i] - lowering[0, i]) / (exact[1] - exact[0]) <= 1.5
