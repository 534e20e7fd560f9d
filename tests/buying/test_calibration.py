"""Calibration routes (issue 24 item 3): the built-in table holds the published figures of
../shared/reference/calibration.md, a user's file adds routes, and a sheet's ε and η get the
least demanding route that reaches both, or the reason none does."""

from __future__ import annotations

import math

import pytest

from gfimu_design.errors import InputError
from gfimu_design.io.calibration_routes import load_routes
from gfimu_design.physics.constants import ARCSEC_TO_RAD, DEG_TO_RAD

ARCSEC, UM = ARCSEC_TO_RAD, 1e-6


def test_the_builtin_table_holds_the_published_figures():
    """calibration.md: as assembled 1.26° and 60 µm (the worst of 0.67–1.26° per part and of
    ±25–60 µm), the precision stage 18″ (5e-3°), the rate table's systematic limit 10 µm
    (100 ppm × 0.1 m), practice limits 10″ and 1 µm; routes with no published figure give
    none. Exact to 1e-12 relative (unit conversions of the typed figures)."""
    table = load_routes()
    routes = {route.name: route for route in table.routes}
    assert routes["as assembled"].misalignment.value == pytest.approx(1.26 * DEG_TO_RAD,
                                                                      rel=1e-12)
    assert routes["as assembled"].position.value == pytest.approx(60 * UM, rel=1e-12)
    assert routes["precision two-axis stage"].misalignment.value == pytest.approx(
        18 * ARCSEC, rel=1e-12)
    assert routes["rate table, centripetal terms"].position.value == pytest.approx(10 * UM,
                                                                                  rel=1e-12)
    assert routes["multi-face static, whole array"].misalignment is None
    assert routes["self-calibration from the array's own motion"].position is None
    assert table.practice.misalignment == pytest.approx(10 * ARCSEC, rel=1e-12)
    assert table.practice.position == pytest.approx(1 * UM, rel=1e-12)
    assert all(route.source for route in table.routes)


def test_a_sheet_gets_the_least_demanding_route_that_reaches_it():
    table = load_routes()
    assert table.route_for(2 * DEG_TO_RAD, 100 * UM)["calibration_route"] == "as assembled"
    assert table.route_for(1 * DEG_TO_RAD, 100 * UM)["calibration_route"] == \
        "precision two-axis stage"
    rate_table = table.route_for(30 * ARCSEC, 12 * UM)
    assert rate_table["calibration_route"] == "rate table, centripetal terms"
    assert rate_table["calibration_reason"] == (
        "reaches ε 18″ (derived from the source's data), η 10 µm (derived from the source's "
        "data); source: Nieminen et al. (Tampere), multi-position rate-table calibration of "
        "alignment and position (abstract)")


def test_a_sheet_beyond_every_route_says_which_line_and_whether_practice_reaches_it():
    """The default design's joint sheet (ε 18.8″, η 6.82 µm): η is finer than the table's
    finest (10 µm) but within practice (1 µm); ε 5″ and η 0.5 µm are beyond practice."""
    table = load_routes()
    within = table.route_for(18.8 * ARCSEC, 6.82 * UM)
    assert within["calibration_route"] is None
    assert within["calibration_reason"].startswith("η 6.82 µm")
    assert "10 µm" in within["calibration_reason"]
    assert "within published practice" in within["calibration_reason"]
    beyond = table.route_for(5 * ARCSEC, 0.5 * UM)["calibration_reason"]
    assert beyond.count("beyond published practice") == 2 and "ε 5″" in beyond
    assert table.route_for(math.nan, math.nan)["calibration_reason"] == "no sheet"


def test_a_users_route_file_adds_a_route_after_the_builtin_ones(tmp_path):
    path = tmp_path / "routes.toml"
    path.write_text('[[route]]\nname = "our laser tracker"\nmisalignment = { value = "12 '
                    'arcsec", basis = "V" }\nposition = { value = "3 um", basis = "V" }\n'
                    'limit = "tracker"\nsource = "our lab, 2026"\n', encoding="utf-8")
    table = load_routes([path])
    assert table.routes[-1].name == "our laser tracker"
    assert table.route_for(18.8 * ARCSEC, 6.82 * UM)["calibration_route"] == \
        "our laser tracker"
    only = load_routes([path], builtin=False)
    assert [route.name for route in only.routes] == ["our laser tracker"]


@pytest.mark.parametrize("text, field", [
    ('[[route]]\nname = "x"\nlimit = "y"\n', "route[0].source"),
    ('[[route]]\nname = "x"\nlimit = "y"\nsource = "z"\nposition = { value = "3 s" }\n',
     "route[0].position.value"),
    ('[[route]]\nname = "x"\nlimit = "y"\nsource = "z"\nposition = { value = "3 um", '
     'basis = "Q" }\n', "route[0].position.basis"),
    ('[[route]]\nname = "as assembled"\nlimit = "y"\nsource = "z"\n', "not already in"),
    ('[practice]\nmisalignment = "1 arcsec"\nposition = "1 um"\nnote = ""\n', "route"),
])
def test_a_malformed_route_file_names_the_field(tmp_path, text, field):
    path = tmp_path / "routes.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as caught:
        load_routes([path])
    assert field in str(caught.value)
