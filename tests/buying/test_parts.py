"""Parts checked against the sheet, and the allocation re-solved around each (issue 12,
item 2): the catalogue's figures as ../shared/reference/accelerometers.md gives them, each
line's rule, the re-allocation, the ranking, the catalogue's errors and the JSON contract."""

import json

import pytest

from gfimu_design.buying.parts import Figure, Part, check, check_parts, flat_row, residuals
from gfimu_design.buying.purchase import PurchaseTerms
from gfimu_design.cli import main
from gfimu_design.derivation.allocation import allocate
from gfimu_design.errors import InputError
from gfimu_design.io.design_input import designs as make_designs
from gfimu_design.io.parts_catalogue import load_catalogue, load_catalogues

G = 9.80665
UG, MG = 1e-6 * G, 1e-3 * G


def _by_name():
    return {part.name: part for part in load_catalogues()}


@pytest.mark.parametrize("name, figure, value", [
    ("ADI ADXL355", "noise_density", 25 * UG),
    ("ADI ADXL355", "bias_tempco", 0.15 * MG),
    ("ADI ADXL357", "noise_density", 75 * UG),
    ("ADI ADXL313", "output_data_rate", 3200.0),
    ("Murata SCA3300-D01", "bandwidth", 70.0),
    ("Murata SCH16T-K01", "bias_stability", 0.05),
    ("Murata SCH16T-K01", "scale_factor_over_temperature", 0.15e-2),
    ("ST IIS3DWB", "bandwidth", 6000.0),
    ("Safran Colibrys MS1010", "noise_density", 34 * UG),
    ("Safran Colibrys MS1100", "bias_over_temperature", 7.0 * MG),
])
def test_builtin_figures_are_the_datasheets(name, figure, value):
    """Spot checks against accelerometers.md, to 1e-12 (the units conversion only)."""
    assert _by_name()[name].figure(figure).value == pytest.approx(value, rel=1e-12)


def test_builtin_catalogue_every_part_sourced_and_ranged():
    """Every part says what it is; the STIM300 (a module with gyroscopes, from a secondary
    source) is not an accelerometer part and is left out (issue 36, item 1)."""
    parts = load_catalogues()
    assert len(parts) == 14
    assert all(p.source and p.ranges and 1 <= p.axes <= 3 and p.kind for p in parts)
    assert not any("STIM300" in p.name for p in parts)
    assert "gyroscope" in _by_name()["Murata SCH16T-K01"].kind
    assert _by_name()["ADI ADXL357"].ranges == pytest.approx((10 * G, 20 * G, 40 * G))
    assert "bandwidth" in _by_name()["ADI ADXL357"].blank  # said, not filled in


def _part(**figures):
    return Part("test part", 3, (2 * G, 16 * G), "a test", {
        name: Figure(value, "max") for name, value in figures.items()})


def test_residual_rules():
    """bias = stability + tempco·span/2 (else the drift over temperature); scale factor adds
    the nonlinearity at F∥; bandwidth falls back to half the output data rate."""
    terms = PurchaseTerms(0.25, -20.0, 60.0)
    part = _part(bias_stability=0.1 * MG, bias_tempco=0.01 * MG, bias_over_temperature=5 * MG,
                 scale_factor_over_temperature=100e-6, scale_factor_nonlinearity=0.001,
                 output_data_rate=400.0)
    got = residuals(part, force_parallel=8 * G, range_=16 * G, terms=terms)
    assert got["bias"].value == pytest.approx(0.1 * MG + 0.01 * MG * 40.0, rel=1e-12)
    assert got["scale_factor"].value == pytest.approx(100e-6 + 0.001 * 2.0, rel=1e-12)
    assert got["bandwidth"].value == 200.0
    assert residuals(_part(), 8 * G, 16 * G, terms)["bias"] is None


def test_check_lines_margins_and_range_choice():
    designs = make_designs({"lever_arm": "0.05 m", "bound": "paper"})
    row = allocate(designs).iloc[0]
    needed = row.force_parallel_m_s2 * 1.25
    part = _part(noise_density=row.noise_density_m_s2_per_rthz / 2, bandwidth=1000.0)
    checked = check(part, row, designs, PurchaseTerms())
    lines = {line["line"]: line for line in checked["lines"]}
    assert checked["range_m_s2"] == 16 * G > needed > 2 * G  # the smallest that covers
    assert lines["range"]["margin"] == pytest.approx(16 * G / needed)
    assert lines["noise_density"]["margin"] == pytest.approx(2.0)
    assert lines["bandwidth"]["margin"] == pytest.approx(10.0)
    assert not checked["meets"] and checked["failing"] == []  # a blank line is not a pass
    assert checked["not_given"] == ["bias", "scale_factor"]
    given = _part(noise_density=row.noise_density_m_s2_per_rthz / 2, bandwidth=1000.0,
                  bias_stability=row.bias_m_s2 / 2, scale_factor_stability=row.scale_factor / 2)
    assert check(given, row, designs, PurchaseTerms())["meets"]
    worse = check(_part(noise_density=row.noise_density_m_s2_per_rthz * 3), row, designs,
                  PurchaseTerms())
    assert not worse["meets"] and worse["failing"] == ["noise_density"]


def test_reallocation_fixes_the_parts_figures_and_holds_the_budget():
    designs = make_designs({"lever_arm": "0.05 m", "omega_max": "3 rev/s",
                            "rate_error": "2 deg/s", "bound": "paper"})
    noise, bias = 20 * UG, 0.1 * MG
    part = _part(noise_density=noise, bias_stability=bias, bandwidth=1000.0)
    sheet, (checked,) = check_parts(designs, None, PurchaseTerms(), [part])
    again = checked["reallocation"]
    assert again["status"] == "optimal"
    assert again["noise_density_m_s2_per_rthz"] == noise and again["bias_m_s2"] == bias
    total = (again["bias_m_s2"] + again["scale_factor"] * sheet.force_parallel_m_s2
             + again["cross_axis"] * sheet.force_orthogonal_m_s2
             + noise * sheet.noise_gain_rthz
             + again["misalignment_tol_rad"] * sheet.misalignment_coeff_m_s2_per_rad
             + again["position_tol_m"] * sheet.position_coeff_per_s2)
    assert total <= sheet.accel_error_budget_m_s2 * (1 + 1e-9)
    assert again["misalignment_tol_rad"] < sheet.misalignment_tol_rad  # noise is worse


@pytest.mark.slow  # whole searches (5-8 s): the full suite's
def test_infeasible_reallocation_says_why_and_ranking():
    designs = make_designs({"lever_arm": "0.05 m", "bound": "paper"})
    row = allocate(designs).iloc[0]
    good = Part("good", 3, (40 * G,), "a test", {
        "noise_density": Figure(row.noise_density_m_s2_per_rthz / 2, "max"),
        "bandwidth": Figure(1000.0, "max"), "bias_stability": Figure(row.bias_m_s2 / 2, "max"),
        "scale_factor_stability": Figure(row.scale_factor / 2, "max")})
    hopeless = Part("hopeless", 3, (40 * G,), "a test", {
        "noise_density": Figure(10 * UG, "typ"), "bias_stability": Figure(1.0, "typ"),
        "bandwidth": Figure(1000.0, "max")})
    small = Part("small", 3, (1 * G,), "a test", {})
    silent = Part("silent", 3, (40 * G,), "a test", {})
    _, ranked = check_parts(designs, None, PurchaseTerms(), [small, silent, hopeless, good])
    assert [c["part"] for c in ranked] == ["good", "silent", "hopeless", "small"]
    assert ranked[0]["meets"] and ranked[0]["reallocation"]["status"] == "optimal"
    # a part that gives nothing fixes nothing: it needs the sheet's own lines, and is not
    # usable (nobody says it reaches them)
    assert ranked[1]["reallocation"]["status"] == "optimal" and not ranked[1]["usable"]
    assert ranked[1]["needs"]["noise_density"] == pytest.approx(
        row.noise_density_m_s2_per_rthz, rel=1e-12)
    assert ranked[2]["reallocation"]["status"] == "infeasible"
    assert "fixed tolerances alone" in ranked[2]["reallocation"]["reason"]
    assert ranked[3]["reallocation"] is None and "range" in ranked[3]["failing"]
    rows = [flat_row(c) for c in ranked]
    assert rows[1]["needs_bias_m_s2"] == pytest.approx(row.bias_m_s2, rel=1e-12)
    assert rows[3]["reallocation_status"] == "not solved: range fails"


@pytest.mark.parametrize("text, field", [
    ('[[part]]\nname = "x"\naxes = 3\nranges = ["2 g"]\n', "part[0].source"),
    ('[[part]]\nname = "x"\naxes = 3\nranges = ["2 m"]\nsource = "s"\n', "part[0].ranges"),
    ('[[part]]\nname = "x"\naxes = 4\nranges = ["2 g"]\nsource = "s"\n', "part[0].axes"),
    ('[[part]]\nname = "x"\naxes = 3\nranges = ["2 g"]\nsource = "s"\n'
     'noise_density = { value = "25 ug/rtHz", spec = "guess" }\n', "part[0].noise_density.spec"),
    ('[[part]]\nname = "x"\naxes = 3\nranges = ["2 g"]\nsource = "s"\nnoise = 1\n',
     "part[0].noise"),
    ('[part]\nname = "x"\n', "part"),
])
def test_bad_catalogue_names_field_and_line(tmp_path, text, field):
    path = tmp_path / "mine.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_catalogue(path)
    assert err.value.field == field and str(path) in err.value.where


def test_duplicate_part_name_refused(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('[[part]]\nname = "ADI ADXL355"\naxes = 3\nranges = ["2 g"]\nsource = "s"\n')
    with pytest.raises(InputError) as err:
        load_catalogues([path])
    assert err.value.field == "part.name"


@pytest.mark.slow  # a whole command run or more (9-15 s): the full suite's
def test_parts_json_contract_and_own_catalogue(capsys, tmp_path):
    mine = tmp_path / "mine.toml"
    mine.write_text('[[part]]\nname = "My part"\naxes = 1\nranges = ["50 g"]\nsource = "mine"\n'
                    'noise_density = { value = "1 ug/rtHz", spec = "max" }\n'
                    'bandwidth = { value = "1 kHz", spec = "max" }\n'
                    'assumed = { bias = "1 ug", scale_factor = "1 ppm" }\n')
    status = main(["parts", "--format", "json", "--catalogue", str(mine)])
    data = json.loads(capsys.readouterr().out)
    assert status == 0 and len(data["parts"]) == 15
    assert data["parts"][0]["assumed"] == ["bias", "scale_factor"]  # said, on the output
    assert "assumed (stated by you, not the datasheet)" in data["parts"][0]["reason"]
    for item in data["parts"]:
        assert {"part", "meets", "failing", "source"} <= set(item)
        assert isinstance(item["meets"], bool) and isinstance(item["failing"], list)
    assert data["parts"][0]["part"] == "My part" and data["parts"][0]["meets"]
    status = main(["parts", "--format", "csv", "--no-builtin-catalogue", "--catalogue",
                   str(mine)])
    header, row = capsys.readouterr().out.splitlines()
    assert status == 0 and "reallocation_status" in header and row.startswith("My part")


def test_parts_bad_catalogue_one_message(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[part]]\nname = "x"\naxes = 3\nranges = ["2 g"]\nsource = "s"\n'
                   'bandwidth = { value = "fast" }\n')
    status = main(["parts", "--catalogue", str(bad)])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "bad.toml:6" in err


def test_a_parts_figures_offer_the_production_model_their_spec_types_mean():
    """Issue 36, item 3: a guaranteed maximum is a maximum, a ±3σ limit a ±3σ one, and a
    figure of another spec type (typ, unstated, residual) is no limit of the spread: said so,
    taken as ±3σ. The string is a --yield-model the yield grade reads."""
    from gfimu_design.derivation.production import parse_model

    designs = make_designs({"lever_arm": "0.05 m", "bound": "paper"})
    row = allocate(designs).iloc[0]
    terms = PurchaseTerms()
    parts = _by_name()
    adxl355 = check(parts["ADI ADXL355"], row, designs, terms)
    assert adxl355["yield_model"] == "normal, bias=max" and adxl355["yield_model_basis"] == \
        "bias: max"
    sch16t = check(parts["Murata SCH16T-K01"], row, designs, terms)
    assert sch16t["yield_model"] == "normal"
    assert sch16t["yield_model_basis"] == "bias: 3sigma; scale factor: 3sigma"
    ms1010 = check(parts["Safran Colibrys MS1010"], row, designs, terms)
    assert "unstated (no limit of the spread: taken as a ±3σ limit, an assumption)" in \
        ms1010["yield_model_basis"]
    assert parse_model(adxl355["yield_model"]).spec("bias") == "max"
