"""The joint worst case (physics/joint_worst_case.py, its search physics/worst_state_search.py)
and its witness (physics/witness.py):
the per-state bound holds in the exact model, the certified upper bound is never below any
sampled state, and a witness replays through an independent implementation of (1)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gfimu_design.physics.array import six_axis, tilted_axes
from gfimu_design.physics.builtin_layouts import layout
from gfimu_design.physics.envelope import MotionEnvelope
from gfimu_design.physics.joint_worst_case import (
    JointModel,
    product_vector,
    rate_error_bound,
    state_bounds,
    state_gains,
    tolerance_vector,
)
from gfimu_design.physics.readings import Motion
from gfimu_design.physics.witness import illegal, imperfect_readings, make_witness, replay
from gfimu_design.physics.worst_state_search import _cone_hulls, _on_sphere, search

TOLERANCES = {"bias": 2e-3, "scale_factor": 7e-5, "cross_axis": 2e-4, "noise_density": 1e-4,
              "misalignment": 8e-5, "position": 7e-6}
BANDWIDTH_HZ, SIGMAS = 100.0, 3.0
NOISE_GAIN = SIGMAS * np.sqrt(BANDWIDTH_HZ)


def _model(array, envelope, omega_min):
    return JointModel.of(array, envelope, omega_min, NOISE_GAIN)


def _legal_states(rng, envelope, omega_min, component, count):
    """Random states with |ω_j| ≥ ω* (j = component), on and inside the envelope."""
    motion = envelope.sample(rng, count * 4, on_boundary=True)
    inside = envelope.sample(rng, count * 4)
    omega = np.vstack([motion.omega, inside.omega])
    keep = np.abs(omega[:, component]) >= omega_min
    pick = lambda a, b: np.vstack([a, b])[keep][:count]  # noqa: E731
    return (pick(motion.specific_force, inside.specific_force), omega[keep][:count],
            pick(motion.angular_accel, inside.angular_accel))


def _per_state_bound(model, states, component):
    """The sign-aware per-state bound E (what the branch-and-bound bounds over boxes)."""
    lowering, raising = state_bounds(model, *states, np.full(len(states[0]), component),
                                     tolerance_vector(TOLERANCES))
    return rate_error_bound(lowering, np.abs(states[1][:, component]), raising=raising)


def _posynomial_bound(model, states, component):
    """The per-state bound of the exchange's posynomial (every product at its largest)."""
    t = tolerance_vector(TOLERANCES)
    gains, products = state_gains(model, *states, np.full(len(states[0]), component))
    return rate_error_bound(gains @ t + products @ product_vector(t),
                            np.abs(states[1][:, component]))


CASES = [
    ("six, no specific force", six_axis(0.1), MotionEnvelope(0.0, 31.4, 0.0), 12.6),
    ("six, spin-up", six_axis(0.05), MotionEnvelope(0.0, 20.0, 0.0), 3.0),
    ("nine", layout("nine", 0.1), MotionEnvelope(0.0, 31.4, 0.0), 12.6),
    ("six, 1 g and 40 rad/s²", six_axis(0.1), MotionEnvelope(9.81, 31.4, 40.0), 12.6),
    ("six, gravity dominates", six_axis(0.05), MotionEnvelope(9.81, 3.0, 0.0), 1.0),
]
HARD_CASES = [
    ("tetrahedron, 2 g and 200 rad/s²", layout("tetrahedron", 0.05),
     MotionEnvelope(19.6, 20.0, 200.0), 5.0),
    ("nine, 2 g", layout("nine", 0.05), MotionEnvelope(19.6, 20.0, 0.0), 5.0),
]


@pytest.mark.parametrize("name, array, envelope, omega_min", CASES, ids=[c[0] for c in CASES])
@pytest.mark.slow
def test_certified_upper_bound_is_never_below_a_sampled_state(name, array, envelope, omega_min):
    """Branch-and-bound: no sampled legal state (20 000 per component) has a per-state bound
    above the certified upper bound, and the best state is within the search's gap (1 %)
    of it (so within that gap of the sampled best too: the search prunes at its gap, and
    may stop up to 1 % below a state it did not visit)."""
    model = _model(array, envelope, omega_min)
    found = search(model, tolerance_vector(TOLERANCES), rtol=1e-2)
    rng = np.random.default_rng(7)
    sampled = max(float(_per_state_bound(model, _legal_states(rng, envelope, omega_min, j,
                                                               20000), j).max())
                  for j in range(3))
    assert sampled <= found.upper
    assert found.value <= found.upper <= found.value * (1 + 1e-2) + 1e-15


@settings(max_examples=12, deadline=None)
@given(name=st.sampled_from(["six", "nine", "tetrahedron"]),  # the cube observes no rate
       lever_arm=st.floats(0.01, 0.2), force=st.sampled_from([0.0, 9.81, 19.6]),
       omega_max=st.floats(3.0, 40.0), accel=st.sampled_from([0.0, 30.0]),
       share=st.floats(0.2, 0.8), scale=st.floats(0.1, 30.0), seed=st.integers(0, 2**32 - 1))
@pytest.mark.slow
def test_certified_upper_bound_holds_over_random_envelopes_and_arrays(
        name, lever_arm, force, omega_max, accel, share, scale, seed):
    """Any built-in layout that observes the rate, any size, envelope and tolerances (the
    test's, times 0.1 to 30): a search held to 6 000 boxes reports an upper bound that no
    sampled legal state's per-state bound exceeds (2 000 per component), nor the witness
    of its own best state."""
    array, envelope = layout(name, lever_arm), MotionEnvelope(force, omega_max, accel)
    model = _model(array, envelope, share * omega_max)
    tolerances = {key: value * scale for key, value in TOLERANCES.items()}
    t = tolerance_vector(tolerances)
    found = search(model, t, max_nodes=6_000)
    rng = np.random.default_rng(seed)
    for j in range(3):
        states = _legal_states(rng, envelope, share * omega_max, j, 2000)
        lowering, raising = state_bounds(model, *states, np.full(len(states[0]), j), t)
        assert np.all(rate_error_bound(lowering, np.abs(states[1][:, j]), raising=raising)
                      <= found.upper)
    witness = make_witness(array, tolerances, tolerances["noise_density"]
                           * np.sqrt(BANDWIDTH_HZ), SIGMAS, found.state, found.component)
    assert witness["rate_error_rad_s"] <= found.upper


@settings(max_examples=60, deadline=None)
@given(face=st.integers(0, 5), corner=st.tuples(*[st.floats(-1, 0.9)] * 2),
       size=st.tuples(*[st.floats(1e-3, 1)] * 2), seed=st.integers(0, 2**32 - 1))
def test_the_direction_hull_holds_every_direction_of_its_cell(face, corner, size, seed):
    """Any linear function is at most its largest value at the hull's vertices over every
    direction of the cube-face cell (so a convex one is too): the hull holds the cell."""
    lower = np.array([corner])
    upper = np.minimum(lower + np.array([size]), 1.0)
    hull = _cone_hulls(np.array([face]), lower, upper)[0]
    rng = np.random.default_rng(seed)
    u = lower + rng.uniform(size=(4000, 2)) * (upper - lower)
    directions = _on_sphere(np.full(4000, face), u)
    functionals = rng.normal(size=(3, 50))
    assert np.all((directions @ functionals).max(0) <= (hull @ functionals).max(0) + 1e-12)


@pytest.mark.parametrize("name, array, envelope, omega_min", HARD_CASES,
                         ids=[c[0] for c in HARD_CASES])
@pytest.mark.slow
def test_upper_bound_stopped_at_its_node_cap_is_still_an_upper_bound(name, array, envelope,
                                                                      omega_min):
    """Envelopes where W0, ω̇ and the rate all matter: a search stopped at 8 000 boxes,
    before it closes its gap, still reports an upper bound no sampled state exceeds."""
    model = _model(array, envelope, omega_min)
    found = search(model, tolerance_vector(TOLERANCES), max_nodes=8_000)
    rng = np.random.default_rng(11)
    sampled = max(float(_per_state_bound(model, _legal_states(rng, envelope, omega_min, j,
                                                               20000), j).max())
                  for j in range(3))
    assert found.nodes >= 8_000 and found.upper > found.value * (1 + 3e-3)  # stopped early
    assert sampled <= found.upper < np.inf


def test_per_state_bound_holds_in_the_exact_model_and_the_corner_pattern_attains_it():
    """At random states, random error patterns inside the box never exceed the per-state
    bound (exact readings of the perturbed unit, exact estimator), and the corner pattern
    (the witness's) reaches it to within 0.1 % (6e-5 seen: the bound is exact to second
    order); the sign-aware bound is never above the posynomial's."""
    array, envelope, omega_min = six_axis(0.1), MotionEnvelope(9.81, 31.4, 40.0), 12.6
    model = _model(array, envelope, omega_min)
    rng = np.random.default_rng(3)
    for component in range(3):
        states = _legal_states(rng, envelope, omega_min, component, 40)
        bounds = _per_state_bound(model, states, component)
        assert np.all(bounds <= _posynomial_bound(model, states, component))
        for index in range(40):
            state = tuple(x[index] for x in states)
            witness = make_witness(array, TOLERANCES, TOLERANCES["noise_density"]
                                   * np.sqrt(BANDWIDTH_HZ), SIGMAS, state, component)
            assert witness["rate_error_rad_s"] <= bounds[index]
            assert witness["rate_error_rad_s"] >= bounds[index] * (1 - 1e-3)
            motion = Motion(*(np.repeat(x[None, :], 200, 0) for x in state))
            errors = _random_pattern(rng, array, 200)
            _, exact, sensor = imperfect_readings(array, motion, errors)
            squares = np.linalg.pinv(_design(array.positions, array.axes))[6:9] @ (
                exact + sensor).T
            rate = np.abs(state[1][component])
            worst = np.max(np.abs(np.sqrt(np.maximum(squares[component], 0)) - rate))
            assert worst <= bounds[index]


def _random_pattern(rng, array, count):
    """Errors inside their boxes: each axis tilted at any azimuth, half of them by exactly ε
    (the cone's rim), the rest within it; cross-axis vectors orthogonal to the real axes."""
    n, t = array.size, TOLERANCES
    direction = rng.normal(size=(count, n, 3))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    toward = rng.normal(size=(count, n, 3))
    toward -= np.sum(toward * array.axes, -1, keepdims=True) * array.axes
    toward /= np.linalg.norm(toward, axis=-1, keepdims=True)
    rim = rng.random((count, n, 1)) < 0.5
    tilt = toward * t["misalignment"] * np.where(rim, 1.0, rng.uniform(size=(count, n, 1)))
    real_axes = tilted_axes(np.broadcast_to(array.axes, tilt.shape), tilt)
    cross = rng.normal(size=(count, n, 3))
    cross -= np.sum(cross * real_axes, -1, keepdims=True) * real_axes
    cross /= np.linalg.norm(cross, axis=-1, keepdims=True)
    sigma = t["noise_density"] * np.sqrt(BANDWIDTH_HZ)
    return {"dp": t["position"] * direction * rng.uniform(size=(count, n, 1)),
            "tilt": tilt,
            "bias": rng.uniform(-1, 1, (count, n)) * t["bias"],
            "scale": rng.uniform(-1, 1, (count, n)) * t["scale_factor"],
            "cross": cross * rng.uniform(size=(count, n, 1)) * t["cross_axis"],
            "noise": rng.uniform(-1, 1, (count, n)) * SIGMAS * sigma}


def _design(positions, axes):
    """H of (1), written out independently: the reading of unknowns (W0, ω̇, ω_jω_k)."""
    rows = []
    for p, e in zip(positions, axes):
        px, py, pz = p
        ex, ey, ez = e
        rows.append([ex, ey, ez, *np.cross(p, e),
                     ex * px - p @ e, ey * py - p @ e, ez * pz - p @ e,
                     ex * py + ey * px, ex * pz + ez * px, ey * pz + ez * py])
    return np.array(rows)


def _independent_replay(witness):
    """The witness's rate error by an implementation of (1) that shares no code with the
    package: specific force at each real position, projected on each real axis."""
    w = np.array(witness["omega_rad_s"])
    wdot = np.array(witness["angular_accel_rad_s2"])
    f0 = np.array(witness["specific_force_m_s2"])
    readings = []
    for p, e, err in zip(witness["positions_m"], witness["axes"],
                         witness["reading_errors_m_s2"]):
        p, e = np.array(p), np.array(e)
        force = f0 + np.cross(wdot, p) + w * (w @ p) - (w @ w) * p
        readings.append(force @ e + err)
    estimator = np.linalg.pinv(_design(np.array(witness["nominal_positions_m"]),
                                       np.array(witness["nominal_axes"])))
    square = (estimator @ np.array(readings))[6 + witness["component"]]
    return abs(np.sqrt(max(square, 0.0)) - abs(w[witness["component"]]))


@pytest.mark.parametrize("name", ["six", "nine", "tetrahedron"])
def test_witness_replays_through_an_independent_reading_model(name):
    """The witness of the worst state: legal (positions within η, axes unit and within ε in
    each angle of nominal) and its rate error the same (1e-9) through the package's replay
    and through the independent one above."""
    array = layout(name, 0.08)
    envelope, omega_min = MotionEnvelope(0.0, 30.0, 0.0), 10.0
    found = search(_model(array, envelope, omega_min), tolerance_vector(TOLERANCES))
    witness = make_witness(array, TOLERANCES, TOLERANCES["noise_density"]
                           * np.sqrt(BANDWIDTH_HZ), SIGMAS, found.state, found.component)
    moved = np.linalg.norm(np.array(witness["positions_m"]) - array.positions, axis=-1)
    assert np.all(moved <= TOLERANCES["position"] * (1 + 1e-12))
    axes = np.array(witness["axes"])
    angle = np.arctan2(np.linalg.norm(np.cross(array.axes, axes), axis=-1),
                       np.sum(array.axes * axes, -1))
    assert np.all(angle <= TOLERANCES["misalignment"] * (1 + 1e-9))  # the cone, every axis
    assert np.all(np.abs(np.linalg.norm(axes, axis=-1) - 1.0) <= 1e-12)  # unit, to rounding
    assert illegal(witness) == []
    value = witness["rate_error_rad_s"]
    assert replay(witness) == pytest.approx(value, rel=1e-12)
    assert _independent_replay(witness) == pytest.approx(value, rel=1e-9)
    assert value == pytest.approx(found.value, rel=5e-3)


def test_sensing_vector_bounds_hold_and_are_reached():
    """The bounds on d = (1 + s)e* + c − e of physics/reading_change.py, for an axis tilted
    by θ ≤ ε in any direction and c ⊥ e*: |d_e| ≤ s + ε²/2 + c·ε, |d⊥| ≤ ε + s·ε + c and |d|
    ≤ ρ = ε + s + c, on 20,000 random axes, tilts up to 0.1 rad, scale factors and cross-axis
    vectors up to 5 %; the worst samples come within 2 % of each (no looser than need be)."""
    rng = np.random.default_rng(11)
    count = 20_000
    e = rng.normal(size=(count, 3))
    e /= np.linalg.norm(e, axis=-1, keepdims=True)
    eps, scale, cross = (rng.uniform(1e-4, top, count) for top in (0.1, 0.05, 0.05))
    rim = rng.random(count) < 0.5
    toward = rng.normal(size=(count, 3))
    toward -= np.sum(toward * e, -1, keepdims=True) * e
    toward /= np.linalg.norm(toward, axis=-1, keepdims=True)
    tilt = toward * (eps * np.where(rim, 1.0, rng.uniform(size=count)))[:, None]
    real = tilted_axes(e, tilt)
    c = rng.normal(size=(count, 3))
    c -= np.sum(c * real, -1, keepdims=True) * real
    c *= (cross / np.linalg.norm(c, axis=-1))[:, None]
    s = scale * rng.choice([-1.0, 1.0], count)
    d = (1 + s)[:, None] * real + c - e
    d_e = np.abs(np.sum(d * e, -1))
    d_across = np.linalg.norm(d - np.sum(d * e, -1, keepdims=True) * e, axis=-1)
    ratios = (d_e / (scale + eps**2 / 2 + cross * eps),
              d_across / (eps + scale * eps + cross), np.linalg.norm(d, axis=-1)
              / (eps + scale + cross))
    for ratio in ratios:
        assert ratio.max() <= 1.0 + 1e-12 and ratio.max() >= 0.98

