"""The single-point GP handed to Clarabel directly, and the Newton polish of its point."""

import math

import numpy as np
import pytest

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


def test_an_almost_solved_program_is_solved_again_on_its_near_binding_constraints(
        monkeypatch):
    """Where Clarabel only "almost" solves a posynomial program, it is solved again with the
    tightest constraint at that point, then with all those near binding: an answer that
    meets every constraint left out is the whole program's optimum (the same as a clean
    solve), reported optimal; where none does, the first answer stands, still flagged."""
    powers = np.eye(6)
    binding = (G / 2, powers)  # Σ (g_j/2)·t_j ≤ 1: binds at the optimum
    slack = (G / 20, powers)  # a tenth of it: never near binding
    clean = conic_gp.solve_posynomial(C, K, [binding, slack], LOWER, UPPER)
    assert clean[0] == "optimal"
    programs, solve = [], conic_gp._posynomial_program

    def almost_at_first(c, k, constraints, lower, upper):
        programs.append(len(constraints))
        status, t = solve(c, k, constraints, lower, upper)
        return ("optimal_inaccurate" if len(programs) == 1 else status), t

    monkeypatch.setattr(conic_gp, "_posynomial_program", almost_at_first)
    status, t = conic_gp.solve_posynomial(C, K, [binding, slack], LOWER, UPPER)
    assert status == "optimal" and programs == [2, 1]  # solved again without the slack one
    cost = lambda t: float(np.sum(C * t ** -K))  # noqa: E731
    assert cost(t) == pytest.approx(cost(clean[1]), rel=1e-8)  # a flat optimum: the cost,
    np.testing.assert_allclose(t, clean[1], rtol=1e-4)  # and the tolerances to its sqrt
    programs.clear()  # two near binding: the tightest alone first, then both if need be
    parallel = (G / 2 * 0.9995, powers)  # implied by the binding one
    status, t = conic_gp.solve_posynomial(C, K, [binding, parallel], LOWER, UPPER)
    assert status == "optimal" and programs == [2, 1]
    assert cost(t) == pytest.approx(cost(clean[1]), rel=1e-8)
    programs.clear()
    other = (G / 2 * np.array([2.0, 0.5, 0.5, 0.5, 0.5, 0.5]), powers)  # binds as well
    both = solve(C, K, [binding, other], LOWER, UPPER)
    assert both[0] == "optimal"
    assert min(conic_gp.posynomial_value(pair, both[1]) for pair in (binding, other)) > 1 - 1e-6
    status, t = conic_gp.solve_posynomial(C, K, [binding, other], LOWER, UPPER)
    assert status == "optimal" and programs == [2, 1, 2]  # alone, it breaks the other
    assert cost(t) == pytest.approx(cost(both[1]), rel=1e-8)

    def almost_far_off(c, k, constraints, lower, upper):  # a first point where none binds
        programs.append(len(constraints))
        if len(programs) == 1:
            return "optimal_inaccurate", LOWER
        return solve(c, k, constraints, lower, upper)

    programs.clear()
    monkeypatch.setattr(conic_gp, "_posynomial_program", almost_far_off)
    status, t = conic_gp.solve_posynomial(C, K, [binding, slack], LOWER, UPPER)
    # solved again with no constraint: every tolerance at its upper limit, which breaks both
    assert programs == [2, 0] and status == "optimal_inaccurate"
    np.testing.assert_array_equal(t, LOWER)
