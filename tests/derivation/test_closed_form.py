"""The closed form's two solutions of the KKT conditions: exact (equal exponents) and Newton."""

import numpy as np
import pytest

from gfimu_design.derivation import closed_form
from gfimu_design.derivation.closed_form import CHUNK_ROWS, kkt_solve


def problems(rng, rows, q, exponent=None, infinite_upper=False):
    """Random normalised problems with feasible rows: bounds over 1–8 decades, weights over
    20, coefficients such that the lower bounds use 2 % to 100 % of the budget."""
    m = 6
    k = np.full(m, exponent if exponent is not None else rng.uniform(0.1, 10.0))
    c = np.exp(rng.uniform(-10.0, 10.0, m))
    lower = np.exp(rng.uniform(-14.0, -6.0, m))
    upper = lower * np.exp(rng.uniform(0.0, 8.0, m) * np.log(10.0))
    if infinite_upper:
        upper[rng.integers(m)] = np.inf
    g = np.exp(rng.uniform(-3.0, 3.0, (rows, m))) / lower
    used = np.sum((g * lower) ** q, axis=1) ** (1.0 / q)
    return g / (used * rng.uniform(1.0, 50.0, rows))[:, None], c, k, lower, upper


@pytest.mark.parametrize("q", [1, 2])
@pytest.mark.parametrize("infinite_upper", [False, True])
def test_exact_agrees_with_newton(q, infinite_upper):
    """Where the exponents are equal, the exact piecewise solution and Newton's method give
    the same tolerances (to 1e-9 relative) and multipliers (1e-8), the budget held to 1e-13."""
    rng = np.random.default_rng(q + 2 * infinite_upper)
    for _ in range(40):
        g, c, k, lower, upper = problems(rng, 500, q, infinite_upper=infinite_upper)
        t_exact, lam_exact = closed_form._exact(g, c, k, lower, upper, q)
        t_newton, lam_newton = closed_form._newton(g, c, k, lower, upper, q)
        np.testing.assert_allclose(t_exact, t_newton, rtol=1e-9)
        np.testing.assert_allclose(lam_exact, lam_newton, rtol=1e-8, atol=0.0)
        binds = np.sum((g * upper) ** q, axis=1) > 1.0
        used = np.sum((g * t_exact) ** q, axis=1)
        np.testing.assert_allclose(used[binds], 1.0, rtol=1e-13)
        assert (lam_exact[~binds] == 0.0).all() and (t_exact[~binds] == upper).all()


def test_exact_is_stationary():
    """The exact solution satisfies the KKT conditions itself: for a tolerance strictly
    inside its bounds, k c t^-k = λ q (g t)^q (to 1e-9), with both sides of every bound."""
    rng = np.random.default_rng(7)
    g, c, k, lower, upper = problems(rng, 2000, 1, exponent=1.0)
    t, lam = closed_form._exact(g, c, k, lower, upper, 1)
    inside = (t > lower * (1 + 1e-9)) & (t < upper * (1 - 1e-9)) & (lam[:, None] > 0)
    assert inside.sum() > 1000 and (t <= lower * (1 + 1e-9)).any() and (~inside).any()
    np.testing.assert_allclose((k * c * t**-k)[inside], (lam[:, None] * g * t)[inside],
                               rtol=1e-9)


def test_a_zero_coefficient_leaves_its_tolerance_at_its_upper_bound():
    """A tolerance that does not enter the budget costs least at its upper bound; the others
    share the whole budget."""
    rng = np.random.default_rng(3)
    g, c, k, lower, upper = problems(rng, 50, 1, exponent=1.0)
    g[:, 2] = 0.0
    t, lam = closed_form._exact(g, c, k, lower, upper, 1)
    assert (t[:, 2] == upper[2]).all()
    np.testing.assert_allclose(np.sum(g * t, axis=1)[lam > 0], 1.0, rtol=1e-13)
    assert (lam > 0).sum() > 10


def test_chunks_equal_one_solve():
    """More rows than a chunk: the chunked solve equals solving each row by itself, and an
    empty input is an empty answer."""
    rng = np.random.default_rng(5)
    g, c, k, lower, upper = problems(rng, 2 * CHUNK_ROWS + 17, 2, exponent=1.5)
    t, lam = kkt_solve(g, c, k, lower, upper, 2)
    for row in rng.integers(0, g.shape[0], 25):
        t_row, lam_row = closed_form._exact(g[row:row + 1], c, k, lower, upper, 2)
        np.testing.assert_array_equal(t[row], t_row[0])
        assert lam[row] == lam_row[0]
    t, lam = kkt_solve(np.empty((0, 6)), c, k, lower, upper, 2)
    assert t.shape == (0, 6) and lam.shape == (0,)


def test_kkt_solve_chooses_newton_for_unequal_exponents(monkeypatch):
    """The exact path needs equal exponents; any difference goes to Newton's method."""
    called = []
    newton = closed_form._newton
    monkeypatch.setattr(closed_form, "_newton", lambda *args: called.append(1) or newton(*args))
    rng = np.random.default_rng(1)
    g, c, k, lower, upper = problems(rng, 3, 1, exponent=1.0)
    kkt_solve(g, c, k, lower, upper, 1)
    assert not called
    k = k.copy()
    k[0] = 1.0 + 1e-12
    kkt_solve(g, c, k, lower, upper, 1)
    assert called
