"""The single-point GP handed to Clarabel directly, and the Newton polish of its point."""

import math

import numpy as np

from gfimu_design.derivation import conic_gp
from gfimu_design.derivation.closed_form import kkt_solve

# a normalised point: six tolerances, the budget binding, two of them at a bound
G = np.array([2.0e3, 3.0e2, 1.0e2, 5.0e2, 80.0, 1.5e3])
C = np.array([1.0e-3, 1.0e-3, 5.0e-3, 1.0e-4, 1.0e-3, 1.0e-4])
K = np.ones(6)
LOWER = np.array([1e-5, 1e-6, 1e-5, 5e-6, 1e-5, 1e-6])
UPPER = np.array([1e-1, 1e-2, 1e-3, 1e-3, 1e-2, 1e-3])


def test_polished_point_is_the_kkt_point():
    """Clarabel's point polished by Newton's method equals the closed form's to 1e-12,
    tolerances and λ, with the budget and a bound binding."""
    for q in (1, 2):
        status, t, lam = conic_gp.solve_point(G, C, K, LOWER, UPPER, q)
        t_closed, lam_closed = kkt_solve(G[None, :], C, K, LOWER, UPPER, q)
        assert status == "optimal"
        assert (np.isclose(t_closed[0], UPPER) | np.isclose(t_closed[0], LOWER)).any()
        np.testing.assert_allclose(t, t_closed[0], rtol=1e-12)
        assert lam == np.float64(lam_closed[0]) or math.isclose(lam, lam_closed[0],
                                                                rel_tol=1e-12)


def test_a_wrong_active_set_is_not_polished(monkeypatch):
    """Polished against an active set that is not the optimum's (a free tolerance held at
    its upper bound, where the cost pulls it inwards) there is no polished point, and a
    point whose polish fails is Clarabel's own, flagged optimal_inaccurate."""
    q = 1
    t_closed, lam_closed = kkt_solve(G[None, :], C, K, LOWER, UPPER, q)
    y = np.log(t_closed[0]) + 1e-5
    inside = (t_closed[0] > LOWER * 1.01) & (t_closed[0] < UPPER * 0.99)
    wrong = inside.copy()
    wrong[np.flatnonzero(inside)[1:]] = False  # only the first free one, wrongly at upper
    start = (y.tolist(), float(lam_closed[0]))
    polished = conic_gp._polished(*start, np.log(G).tolist(), np.log(C).tolist(), K.tolist(),
                                  np.log(LOWER).tolist(), np.log(UPPER).tolist(),
                                  [False] * 6, wrong.tolist(), q)
    assert polished is None
    right = conic_gp._polished(*start, np.log(G).tolist(), np.log(C).tolist(), K.tolist(),
                               np.log(LOWER).tolist(), np.log(UPPER).tolist(),
                               (~inside & np.isclose(t_closed[0], LOWER)).tolist(),
                               (~inside & np.isclose(t_closed[0], UPPER)).tolist(), q)
    np.testing.assert_allclose(np.exp(right[0]), t_closed[0], rtol=1e-12)

    monkeypatch.setattr(conic_gp, "_polished", lambda *args: None)
    status, t, _ = conic_gp.solve_point(G, C, K, LOWER, UPPER, q)
    assert status == "optimal_inaccurate"
    np.testing.assert_allclose(t, t_closed[0], rtol=1e-3)
