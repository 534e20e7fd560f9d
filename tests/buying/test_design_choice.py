"""Synthesis (issue 24 item 2): ``choose`` lists the designs — part × layout × lever arm ×
calibration route — certified to meet Δω*, ranked, with their Pareto front; each row's
design, allocated independently by the joint grade's exchange with the part's figures and
the route's ε and η fixed, is feasible; where none is, the answer says which came closest."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from gfimu_design.buying.design_choice import BUY_MARGIN, CHOICE_KEYS, choose, distinct_routes
from gfimu_design.buying.parts import Figure, Part, fixed_tolerances
from gfimu_design.buying.purchase import PurchaseTerms
from gfimu_design.cli import main
from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.tolerances import resolve
from gfimu_design.io.calibration_routes import load_routes
from gfimu_design.io.design_input import designs as make_designs
from gfimu_design.io.fields import housing
from gfimu_design.physics.builtin_layouts import layout
from tests.catalogue_files import good_catalogue

G = 9.80665
UG = 1e-6 * G
GOOD = Part("good part", 3, (16 * G,), "a test", {
    "noise_density": Figure(60 * UG, "max"), "bandwidth": Figure(1000.0, "max"),
    "bias_stability": Figure(50 * UG, "max"), "scale_factor_stability": Figure(50e-6, "max")})
NOISY = Part("noisy part", 1, (16 * G,), "a test", {
    "noise_density": Figure(2000 * UG, "max"), "bandwidth": Figure(1000.0, "max"),
    "bias_stability": Figure(50 * UG, "max"), "scale_factor_stability": Figure(50e-6, "max")})
DESIGN = {"omega_min": "2 rev/s", "rate_error": "10 deg/s", "specific_force": "2 g"}



@pytest.fixture(scope="module")
def chosen():
    designs = make_designs(DESIGN)
    table, searched = choose(designs, None, PurchaseTerms(), [GOOD, NOISY], load_routes(),
                             housing("100 mm cube"), ("six", "tetrahedron"))
    return designs, table, searched


def test_routes_are_tried_finest_first_one_per_pair_of_figures():
    names = [route.name for route in distinct_routes(load_routes())]
    assert names == ["rate table, centripetal terms", "precision two-axis stage",
                     "as assembled"]


def test_every_design_is_certified_and_feasible_when_allocated_afresh(chosen):
    """Each row: certified upper bound ≤ Δω* (margin ≥ 1); the joint grade's exchange, given
    the part's noise and bias and the route's ε and η as fixed tolerances at that layout and
    lever arm, finds an optimal (certified) sheet. Two rows checked (a second each)."""
    designs, table, _ = chosen
    assert len(table) and (table.part == "good part").all()  # the noisy part never meets it
    assert (table.certified_upper_rad_s <= table.rate_error_rad_s).all()
    assert (table.margin >= 1.0).all()
    for _, row in table.iloc[[0, -1]].iterrows():
        point = replace(designs, layout=layout(row.layout, 1.0), bound="joint",
                        lever_arm=np.array([row.lever_arm_m]),
                        convention="paper" if row.layout == "six" else "exact")
        fixed = fixed_tolerances(resolve(None), {
            "noise_density": 60 * UG, "bias": 50 * UG, "scale_factor": 50e-6,
            "misalignment": row.misalignment_tol_rad, "position": row.position_tol_m})
        assert allocate(point, fixed).status.iloc[0] == "optimal"


def test_designs_fit_the_housing_and_are_ranked_front_first_least_calibration_next(chosen):
    """The Pareto front first (of it and of the rest, those of margin ≥ BUY_MARGIN first);
    within each group the least calibration demand first; each design's housing is the
    smallest cube that holds it (edge 2·v·max|p|)."""
    _, table, searched = chosen
    largest = {name: housing("100 mm cube").lever_arm(layout(name, 1.0))
               for name in ("six", "tetrahedron")}
    assert all(row.lever_arm_m <= largest[row.layout] * (1 + 1e-12)
               for row in table.itertuples())
    order = {name: rank for rank, name in enumerate(
        ["as assembled", "precision two-axis stage", "rate table, centripetal terms"])}
    front = list(table.pareto)
    assert any(front) and front == sorted(front, reverse=True)
    thin = table.margin < BUY_MARGIN
    for group in (table[front_ & thin_] for front_ in (table.pareto, ~table.pareto)
                  for thin_ in (~thin, thin)):
        demand = [order[name] for name in group.calibration_route]
        assert demand == sorted(demand)
    for row in table.itertuples():  # the six's points at ±v, the tetrahedron's at ±v/√3
        reach = row.lever_arm_m * (1.0 if row.layout == "six" else 3 ** -0.5)
        assert row.housing_volume_m3 == pytest.approx((2 * reach) ** 3, rel=1e-12)
    assert list(table.columns) == list(CHOICE_KEYS)
    assert searched["candidates_searched"] >= len(table)
    lost = {"six": "cannot resolve the rate where ω_x = 0, ω_y = 0, ω_z = 0",
            "tetrahedron": "resolve the rate in every direction"}  # issue 27, item 3
    assert all(row.rate_directions.endswith(lost[row.layout]) for row in table.itertuples())


def test_choose_command_answers_with_the_contract_and_says_when_nothing_works(tmp_path,
                                                                             capsys):
    catalogue = good_catalogue(tmp_path)
    base = ["choose", "--no-builtin-catalogue", "--catalogue", str(catalogue), "--layouts",
            "six", "--housing", "100 mm cube", "--specific-force", "2 g", "--omega-min",
            "2 rev/s"]
    assert main([*base, "--rate-error", "10 deg/s", "--format", "json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["designs_found"] == len(record["designs"]) >= 1
    assert all(set(CHOICE_KEYS) <= set(row) for row in record["designs"])
    assert main([*base, "--rate-error", "0.1 deg/s"]) == 3
    error = capsys.readouterr().err
    assert "infeasible: no design meets Δω*; the closest, good part on six" in error


def test_fewer_packages_and_more_margin_in_the_same_housing_dominates():
    """Issue 38: the tetrahedron at 52 mm and the six at 30 mm fill the same 60 mm cube; with
    4 packages against 6 and a margin of 1.395 against 1.154 on one route, the tetrahedron
    dominates (it is on the front, the six is not, and it ranks first); the nine (9
    packages) at the six's size and margin is dominated by the six."""
    from gfimu_design.buying.design_choice import _ranked

    rows = [("six", 6, 0.030, 1.154), ("tetrahedron", 4, 0.052, 1.395),
            ("nine", 9, 0.030, 1.154)]
    table = pd.DataFrame([{"part": "p", "layout": name, "packages": count, "parts_cost": np.nan,
                           "currency": "", "lever_arm_m": v, "housing_volume_m3": 0.06 ** 3,
                           "route_rank": 1, "margin": margin} for name, count, v, margin in rows])
    ranked = _ranked(table)
    assert ranked.layout.tolist()[0] == "tetrahedron"
    assert dict(zip(ranked.layout, ranked.pareto)) == {"tetrahedron": True, "six": False,
                                                       "nine": False}


def test_the_front_is_every_design_no_other_beats_on_every_objective():
    from gfimu_design.buying.design_choice import non_dominated

    objectives = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [2.0, 3.0], [1.0, 3.0]])
    assert non_dominated(objectives).tolist() == [True, True, True, False, True]


@pytest.mark.slow  # whole searches (5-8 s): the full suite's
def test_priced_parts_put_cost_on_the_front(tmp_path):
    """Two parts that both meet 10 °/s, one ten times dearer and quieter (20 against 150
    µg/√Hz): with prices, the parts cost (packages × price) is a third objective; the dear
    part's smallest design (25 mm on the stage, which the cheap one cannot reach) is on the
    front, and where both meet at the same size and route the dear one stays on it only by
    its larger margin (with the margins levelled, it is beaten)."""
    import dataclasses

    cheap = dataclasses.replace(GOOD, name="cheap part", price=5.0, currency="EUR",
                                figures={**GOOD.figures, "noise_density": Figure(150 * UG,
                                                                                 "max")})
    dear = dataclasses.replace(GOOD, name="dear part", price=50.0, currency="EUR",
                               figures={**GOOD.figures, "noise_density": Figure(20 * UG,
                                                                                "max")})
    table, _ = choose(make_designs(DESIGN), None, PurchaseTerms(), [cheap, dear],
                      load_routes(), housing("100 mm cube"), ("six",))
    assert set(table.currency) == {"EUR"}
    assert (table.parts_cost == table.packages * table.part.map(
        {"cheap part": 5.0, "dear part": 50.0})).all()
    front = table[table.pareto]
    assert {"cheap part", "dear part"} <= set(front.part)  # margin and cost both count
    both = table[np.isclose(table.lever_arm_m, 0.0375, rtol=1e-12)
                 & (table.calibration_route == "precision two-axis stage")]
    cheap_row, dear_row = (both[both.part == name].iloc[0] for name in ("cheap part",
                                                                         "dear part"))
    assert cheap_row.pareto and dear_row.margin > cheap_row.margin  # the dear part's only gain
    assert dear_row.pareto  # margin is an objective: more of it keeps the dearer one on
    even = table.assign(margin=1.0)  # were the margins level, the dear one would be beaten
    from gfimu_design.buying.design_choice import _ranked

    ranked = _ranked(even.assign(route_rank=even.calibration_route.map(
        {"as assembled": 2, "precision two-axis stage": 1,
         "rate table, centripetal terms": 0})))
    same = ranked[np.isclose(ranked.lever_arm_m, 0.0375, rtol=1e-12)
                  & (ranked.calibration_route == "precision two-axis stage")]
    assert dict(zip(same.part, same.pareto)) == {"cheap part": True, "dear part": False}


def test_a_price_needs_its_currency(tmp_path):
    from gfimu_design.errors import InputError
    from gfimu_design.io.parts_catalogue import load_catalogue

    path = tmp_path / "priced.toml"
    path.write_text('[[part]]\nname = "p"\naxes = 3\nranges = ["16 g"]\nsource = "s"\n'
                    'price = 12.0\n', encoding="utf-8")
    with pytest.raises(InputError) as caught:
        load_catalogue(path)
    assert "currency" in str(caught.value)
    path.write_text(path.read_text("utf-8") + 'currency = "EUR"\n', encoding="utf-8")
    (part,) = load_catalogue(path)
    assert (part.price, part.currency) == (12.0, "EUR")


def test_a_route_is_skipped_only_when_coarser_in_both_than_one_that_fails(monkeypatch):
    """Routes tried finest first: after one fails, those at least as coarse in ε and in η are
    not searched, but one finer in either still is (a user's table need not be a chain).
    The search is replaced by a rule: feasible where η ≤ 30 µm."""
    from gfimu_design.buying import design_choice
    from gfimu_design.buying.calibration import Practice, Reach, Route, Routes

    def route(name, arcsec, um):
        return Route(name, Reach(arcsec * 4.84813681109536e-06, "V"), Reach(um * 1e-6, "V"),
                     "test", "test")

    table = Routes((route("a", 5, 60), route("b", 10, 80), route("c", 20, 20)),
                   Practice(1e-5, 1e-6, ""))
    searched = []

    def rule(point, tolerances):
        searched.append(round(tolerances["position"].fixed * 1e6))
        return 0.1 if tolerances["position"].fixed <= 30e-6 else 1.0

    monkeypatch.setattr(design_choice, "certified_rate_error", rule)
    rows, _ = choose(make_designs(DESIGN), None, PurchaseTerms(), [GOOD], table,
                     housing("100 mm cube"), ("six",))
    assert searched[:2] == [60, 20]  # b (coarser than a in both) skipped, c searched
    assert set(rows.calibration_route) == {"c"}


def test_a_users_array_is_tried_beside_the_builtin_layouts(tmp_path, capsys):
    """examples/array.toml is the six-unit written out: tried beside the built-in six, at
    the same lever arms (the same shape fits the housing alike), it gets the same certified
    rate errors (to 1e-9: the same search on the same numbers, the array read from text)."""
    from pathlib import Path

    array = str(Path(__file__).resolve().parents[2] / "examples" / "array.toml")
    catalogue = good_catalogue(tmp_path)
    assert main(["choose", "--no-builtin-catalogue", "--catalogue", str(catalogue),
                 "--layouts", "six", "--array", array, "--housing", "100 mm cube",
                 "--specific-force", "2 g", "--omega-min", "2 rev/s", "--rate-error",
                 "10 deg/s", "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)["designs"]
    mine = {(r["lever_arm_m"], r["calibration_route"]): r["certified_upper_rad_s"]
            for r in rows if r["layout"] == array}
    builtin = {(r["lever_arm_m"], r["calibration_route"]): r["certified_upper_rad_s"]
               for r in rows if r["layout"] == "six"}
    assert mine and mine.keys() == builtin.keys()
    for key, value in mine.items():
        assert value == pytest.approx(builtin[key], rel=1e-9)


BLANK = Part("blank part", 3, (16 * G,), "a test", {
    "noise_density": Figure(60 * UG, "max"), "bandwidth": Figure(1000.0, "max")})
"""GOOD without the bias and scale factor: a datasheet that does not give them."""


@pytest.fixture(scope="module")
def with_blanks():
    designs = make_designs(DESIGN)
    stated = dataclasses.replace(BLANK, name="stated part", assumed={
        "bias": Figure(50 * UG, "assumed"), "scale_factor": Figure(50e-6, "assumed")})
    table, searched = choose(designs, None, PurchaseTerms(), [GOOD, BLANK, stated],
                             load_routes(), housing("100 mm cube"), ("six",))
    return designs, table, searched


def test_a_figure_no_datasheet_gives_is_never_ranked(with_blanks):
    """Issue 36, item 1: a part whose datasheet gives no bias or scale factor is not ranked
    (it was, credited with 1 µg and 1 ppm); it is listed apart with what it must give, and
    those values are certified: the search proves Δω* at them, and not at 1.1× them (the
    bisection's 1 % in log)."""
    from gfimu_design.buying import design_choice

    designs, table, searched = with_blanks
    assert "blank part" not in set(table.part)
    apart = searched["needing_figures"]
    assert set(apart.part) == {"blank part"} and len(apart) == 1  # one per part and layout
    row = apart.iloc[0]
    assert set(row.needs) == {"bias", "scale_factor"} and row.assumed == ["bias", "scale_factor"]
    assert row.certified_upper_rad_s <= row.rate_error_rad_s and not row.pareto
    point = replace(designs, layout=layout("six", 1.0), bound="joint",
                    lever_arm=np.array([row.lever_arm_m]))
    values = {**{"cross_axis": resolve(None)["cross_axis"].lower, "noise_density": 60 * UG,
                 "misalignment": row.misalignment_tol_rad, "position": row.position_tol_m},
              **row.needs}
    assert design_choice.certified_within(point, values) is not None
    looser = {**values, **{key: 1.1 * value for key, value in row.needs.items()}}
    assert design_choice.certified_within(point, looser) is None


def test_a_value_the_user_states_ranks_the_part_and_is_marked_assumed(with_blanks):
    """The same part with the bias and scale factor stated (``assumed``) is ranked as the
    part whose datasheet gives them is, to the same certified bounds (the same search on the
    same numbers), and every row says which lines were assumed."""
    _, table, _ = with_blanks
    stated, good = table[table.part == "stated part"], table[table.part == "good part"]
    assert len(stated) == len(good) >= 1
    assert all(row == ["bias", "scale_factor"] for row in stated.assumed)
    assert all(row == [] for row in good.assumed)
    assert np.allclose(sorted(stated.certified_upper_rad_s), sorted(good.certified_upper_rad_s),
                       rtol=1e-12)


@pytest.mark.slow
def test_the_issue_example_is_no_longer_a_recommendation(capsys):
    """The issue's example: the built-in catalogue in an 80 mm cube at 4 °/s ranked the
    IIS3DWB six-unit first on 1 µg and 1 ppm nobody gave. Now no design is ranked (no part
    whose datasheet gives every line meets it), the IIS3DWB is listed apart with the bias
    and scale factor it needs, and with a bias of 1 mg and scale factor of 1e-3 stated it is
    not feasible (the issue's 6.4 °/s against 4 °/s)."""
    base = ["choose", "--omega-min", "2rev/s", "--omega-max", "4rev/s", "--rate-error",
            "4deg/s", "--specific-force", "2g", "--housing", "80 mm cube", "--layouts", "six",
            "--format", "json"]
    assert main(base) == 3
    record = json.loads(capsys.readouterr().out)
    assert record["designs"] == []
    iis3dwb = [row for row in record["designs_needing_figures"] if row["part"] == "ST IIS3DWB"]
    assert iis3dwb and set(iis3dwb[0]["needs"]) == {"bias", "scale_factor"}
    assert main([*base, "--assume", "ST IIS3DWB:bias=1 mg", "--assume",
                 "ST IIS3DWB:scale_factor=1e-3"]) == 3
    record = json.loads(capsys.readouterr().out)
    assert not any(row["part"] == "ST IIS3DWB" for row in record["designs"])


@pytest.mark.slow  # a whole command run or more (9-15 s): the full suite's
def test_prices_in_different_currencies_are_not_compared():
    """Issue 37: a 600 JPY design was marked dominated by a 300 EUR one. With two currencies
    the cost is no Pareto axis (no exchange rate is invented), so a design is dominated only
    on size and calibration demand, as without prices."""
    yen = dataclasses.replace(GOOD, name="yen part", price=100.0, currency="JPY")
    euro = dataclasses.replace(GOOD, name="euro part", price=50.0, currency="EUR")
    unpriced, _ = choose(make_designs(DESIGN), None, PurchaseTerms(), [GOOD], load_routes(),
                         housing("100 mm cube"), ("six",))
    table, _ = choose(make_designs(DESIGN), None, PurchaseTerms(), [yen, euro], load_routes(),
                      housing("100 mm cube"), ("six",))
    assert set(table.currency) == {"JPY", "EUR"}
    for name in ("yen part", "euro part"):
        assert list(table[table.part == name].pareto) == list(unpriced.pareto)


def test_a_design_certified_at_its_limit_is_not_the_buy_where_one_has_margin():
    """A design of the front certified at Δω* itself (margin 1.0, in a smaller housing) ranks
    after one of margin 1.4 (BUY_MARGIN 1.1): the first-ranked design is the buy; it is still
    listed, and still on the front."""
    from gfimu_design.buying.design_choice import BUY_MARGIN, _ranked

    table = pd.DataFrame([{"part": "p", "layout": "tetrahedron", "packages": 4,
                           "parts_cost": np.nan, "currency": "", "lever_arm_m": v,
                           "housing_volume_m3": edge ** 3, "route_rank": 1, "margin": margin}
                          for v, edge, margin in ((0.0433, 0.05, 1.0), (0.065, 0.075, 1.4))])
    ranked = _ranked(table)
    assert BUY_MARGIN == 1.1 and ranked.margin.tolist() == [1.4, 1.0]
    assert ranked.pareto.all()
