"""One design, one record (issue 38): the chosen design's sheet is met line by line by its own
part and route, by construction; its certificate holds at the sheet's own tolerances (the
witness replays below Δω*); where nothing fits, every single change offered is one at which
choose then ranks a design; requirements says when its sheet is not buildable as it is."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gfimu_design.buying.design import housing_fit
from gfimu_design.buying.design_choice import choose
from gfimu_design.buying.purchase import PurchaseTerms
from gfimu_design.cli import main
from gfimu_design.io.calibration_routes import load_routes
from gfimu_design.io.design_input import designs as make_designs
from gfimu_design.io.fields import housing
from gfimu_design.physics.builtin_layouts import layout
from gfimu_design.physics.witness import replay
from tests.buying.test_design_choice import DESIGN, GOOD, NOISY


@pytest.fixture(scope="module")
def chosen():
    designs = make_designs(DESIGN)
    table, searched = choose(designs, None, PurchaseTerms(), [GOOD, NOISY], load_routes(),
                             housing("100 mm cube"), ("six", "tetrahedron"))
    return designs, table, searched["design"]


def test_the_chosen_design_is_the_first_ranked_and_its_part_meets_its_sheet(chosen):
    """Its part, layout, lever arm, route and certified bound are the first row's; on every
    line the design gives (range, bandwidth, noise, bias, scale factor: the part's figures;
    ε, η: the route's) it passes; the sheet's noise, bias and scale factor are the part's
    own figures exactly, and its ε and η no tighter than the route reaches."""
    _, table, design = chosen
    first = table.iloc[0]
    for key in ("part", "layout", "lever_arm_m", "calibration_route",
                "certified_upper_rad_s", "margin"):
        assert design[key] == first[key], key
    lines = {line["key"]: line for line in design["requirement"]["sheet"]}
    assert design["requirement"]["status"] == "optimal"
    assert all(line["passes"] for line in lines.values() if line["given_si"] is not None)
    assert lines["cross_axis"]["passes"] is None  # nobody gives it: said, not passed
    figures = GOOD.figures  # exactly: the sheet's lines are the part's figures
    assert lines["noise_density_m_s2_per_rthz"]["value_si"] == figures["noise_density"].value
    assert lines["bias_m_s2"]["value_si"] == figures["bias_stability"].value
    assert lines["scale_factor"]["value_si"] == figures["scale_factor_stability"].value
    assert lines["misalignment_tol_rad"]["value_si"] >= design["route_misalignment_rad"]
    assert lines["position_tol_m"]["value_si"] >= design["route_position_m"] * (1 - 1e-9)


def test_the_design_sheets_witness_replays_below_its_certified_bound(chosen):
    """The sheet's own certificate: the witness (a legal unit at the sheet's tolerances)
    replays, in the exact model, at most the certified upper bound (to 1e-9) and within
    Δω*."""
    designs, _, design = chosen
    requirement = design["requirement"]
    found = replay(requirement["witness"])
    assert found <= requirement["certified_upper_rad_s"] * (1 + 1e-9)
    assert found <= float(designs.rate_error[0])


@pytest.mark.parametrize("name, shape, v, volume", [
    ("six", "60 mm cube", 0.03, 0.06 ** 3), ("tetrahedron", "60 mm cube", 0.03 * 3 ** 0.5,
                                             0.06 ** 3),
    ("six", "60 mm cube", 0.015, 0.03 ** 3), ("six", "30 mm sphere", 0.015,
                                               4 / 3 * np.pi * 0.015 ** 3)])
def test_the_housing_a_design_fits_is_the_smallest_of_the_shape_asked(name, shape, v, volume):
    """Issue 38: the tetrahedron at 52 mm fills the 60 mm cube the six fills at 30 mm; half
    the lever arm, an eighth of the volume; a sphere's radius is the lever arm."""
    fitted = housing_fit(housing(shape), layout(name, 1.0), v)
    assert fitted.shape == housing(shape).shape
    assert fitted.volume_m3 == pytest.approx(volume, rel=1e-12)


@pytest.mark.slow
def test_each_change_offered_where_nothing_fits_makes_choose_rank_a_design(capsys):
    """The README's order at 2 °/s on the six-unit: nothing fits; the looser Δω* offered
    (the closest design's full-search bound, plus the search's 5 %) and the higher ω*
    offered each make choose rank a design — the issue's complaint was a closest design
    whose error, given as a Δω*, still found nothing."""
    base = ["choose", "--config", "examples/order.toml", "--housing", "100 mm cube",
            "--assume", "ST IIS3DWB:bias=1 mg", "--assume", "ST IIS3DWB:scale_factor=0.03 %",
            "--layouts", "six", "--format", "json"]
    assert main([*base, "--rate-error", "2 deg/s"]) == 3
    record = json.loads(capsys.readouterr().out)
    changes = {change["change"]: change for change in record["changes"]}
    assert record["closest"]["part"] == "ST IIS3DWB"
    assert record["closest"]["certified_upper_rad_s"] >= record["closest"]["reached_rad_s"]
    assert changes["lever_arm"]["breaks"] and not changes["lever_arm"]["within_limits"]
    for name, option in (("rate_error", "--rate-error"), ("omega_min", "--omega-min")):
        value = changes[name]["value_si"]
        assert value is not None, name
        again = [*base, "--rate-error", "2 deg/s", option, f"{value!r} rad/s"]
        if name == "rate_error":
            again = [*base, option, f"{value!r} rad/s"]
        assert main(again) == 0, name
        assert json.loads(capsys.readouterr().out)["designs"], name


@pytest.mark.slow
def test_requirements_says_when_its_sheet_is_not_buildable(capsys):
    """A small drone's sheet (0.5–3 rev/s, 4 g, 2 °/s at 20 mm) is solved, but no catalogue
    part meets it as bought and no route reaches its ε: the first line says so, and JSON
    has ``buildable`` false with the reason, and what real parts do there: choose's closest
    design at that layout and lever arm with each change that would make it work."""
    argv = ["requirements", "--omega-min", "0.5 rev/s", "--omega-max", "3 rev/s",
            "--specific-force", "4 g", "--rate-error", "2 deg/s", "--lever-arm", "20 mm"]
    assert main(argv) == 0
    first = capsys.readouterr().out.splitlines()[1]
    assert first.startswith("  not buildable as it stands: no catalogue part meets")
    assert main([*argv, "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["buildable"] is False and "no calibration route reaches" in \
        data["buildable_reason"] and list(data)[:4] == ["bound", "grade", "status", "sheet"]
    assert data["closest"]["lever_arm_m"] == pytest.approx(0.02, rel=1e-12)
    assert "with real parts here: the closest, " in data["buildable_reason"]
    assert any(change["change"] == "rate_error" for change in data["changes"])


def test_a_report_where_nothing_fits_leads_with_the_closest_and_what_would_change(tmp_path,
                                                                                  capsys):
    """choose --report where no design is ranked: the page leads with the message the
    terminal printed (the closest design, what would work), and changes.csv holds each
    change; --out writes no sheet then, and says so."""
    import pandas as pd

    from tests.catalogue_files import good_catalogue

    out, book = tmp_path / "report", tmp_path / "buy.xlsx"
    argv = ["choose", "--no-builtin-catalogue", "--catalogue", str(good_catalogue(tmp_path)),
            "--layouts", "six", "--housing", "100 mm cube", "--specific-force", "2 g",
            "--omega-min", "2 rev/s", "--rate-error", "0.1 deg/s", "--report", str(out),
            "--out", str(book)]
    assert main(argv) == 3
    err = capsys.readouterr().err
    assert "the closest, good part on six" in err and "no design is ranked: no sheet" in err
    assert not book.exists()
    changes = pd.read_csv(out / "changes.csv")
    assert "rate_error" in set(changes.change)
    page = (out / "report.html").read_text("utf-8")
    assert "the closest, good part on six" in page


def test_parts_where_no_part_is_usable_says_what_would_change_that_as_choose_does(tmp_path,
                                                                                  capsys):
    """parts with no usable part: exit 3, and the closest real design at its layout and
    lever arm with each single change — the same record choose gives (``closest``,
    ``changes``), the looser Δω* among them."""
    from tests.catalogue_files import good_catalogue

    argv = ["parts", "--no-builtin-catalogue", "--catalogue", str(good_catalogue(tmp_path)),
            "--specific-force", "2 g", "--omega-min", "2 rev/s", "--rate-error", "0.1 deg/s",
            "--lever-arm", "50 mm", "--format", "json"]
    assert main(argv) == 3
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["closest"]["part"] == "good part" and data["closest"]["lever_arm_m"] == 0.05
    rate = next(c for c in data["changes"] if c["change"] == "rate_error")
    assert rate["value_si"] > 0.1 * np.pi / 180 and "a looser Δω*" in captured.err
