"""What a part can reach (issue 24 item 1): for every part, whether it meets the sheet as
bought (each line's margin), the smallest Δω* and lever arm it reaches with its figures
fixed (certified in the joint grade), what calibration must then reach, and one verdict a
buyer reads without a legend, with the reason whenever it cannot."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from gfimu_design.buying.parts import Figure, Part, fixed_tolerances
from gfimu_design.buying.purchase import PurchaseTerms
from gfimu_design.buying.remedies import smallest_rate_error
from gfimu_design.cli import main
from gfimu_design.derivation.tolerances import resolve
from gfimu_design.io.design_input import designs as make_designs
from gfimu_design.io.part_verdicts import judge_parts
from gfimu_design.io.parts_catalogue import load_catalogues, with_assumptions

G = 9.80665
UG = 1e-6 * G
CONTRACT = ("part", "meets", "usable", "best_rate_error_rad_s", "lever_arm_min_m",
            "misalignment_tol_rad", "position_tol_m", "verdict", "reason", "source")

SUPERB = Part("superb part", 3, (100 * G,), "a test", {
    "noise_density": Figure(1 * UG, "max"), "bandwidth": Figure(1000.0, "max"),
    "bias_stability": Figure(1 * UG, "max"), "scale_factor_stability": Figure(1e-6, "max")})


@pytest.fixture(scope="module")
def judged():
    """The built-in catalogue and a part that beats every line, at the default design; the
    IIS3DWB and the ADXL357 with the bias and scale factor their datasheets do not give
    stated as a user would (``assumed``)."""
    designs = make_designs({})
    parts = with_assumptions(load_catalogues(), [
        "ST IIS3DWB:bias=0.25 mg", "ST IIS3DWB:scale_factor=10 ppm",
        "ADI ADXL357:scale_factor=100 ppm"])
    sheet, checked = judge_parts(designs, None, PurchaseTerms(), [*parts, SUPERB])
    return designs, sheet, {part["part"]: part for part in checked}


def test_every_part_answers_with_a_verdict_and_the_contract_keys(judged):
    _, _, parts = judged
    assert len(parts) == 15
    for part in parts.values():
        assert set(CONTRACT) <= set(part) and part["verdict"]
        if not part["usable"]:
            assert part["verdict"].startswith("cannot") and part["reason"]


def test_a_part_that_beats_every_line_meets_as_bought(judged):
    _, sheet, parts = judged
    superb = parts["superb part"]
    assert superb["meets"] and superb["usable"] and superb["verdict"] == "meets as bought"
    assert "smallest margin" in superb["reason"]
    # its re-allocation, around figures better than the sheet's, asks less of calibration
    assert superb["misalignment_tol_rad"] >= float(sheet["misalignment_tol_rad"])
    assert superb["position_tol_m"] >= float(sheet["position_tol_m"])


def test_range_rules_a_part_out_in_the_buyers_words(judged):
    """The default envelope needs 13.8 g of range (F∥ = 11.06 g with 25 % headroom); the
    ADXL355's largest is 8 g."""
    verdict = judged[2]["ADI ADXL355"]["verdict"]
    assert verdict == "cannot: range 13.8 g needed, part has 8 g"


def test_a_line_no_datasheet_gives_cannot_be_told_and_says_what_it_needs(judged):
    """Issue 36, item 1: the ADXL372 gives no noise density, bias or scale factor; its verdict
    says what each must be (the sheet's own lines: it fixes nothing), never a value it was
    credited with; it is not usable and reaches nothing."""
    designs, sheet, parts = judged
    part = parts["ADI ADXL372"]
    assert part["verdict"].startswith("cannot tell: needs noise density ≤ ")
    assert part["verdict"].endswith("(not in its datasheet: ask the vendor)")
    assert not part["usable"] and part["best_rate_error_rad_s"] is None
    assert part["needs"]["bias"] == pytest.approx(float(sheet["bias_m_s2"]), rel=1e-12)
    assert part["assumed"] == []


def test_a_part_usable_after_calibration_says_to_what_and_what_it_fails_as_bought(judged):
    """The ST IIS3DWB with a stated bias of 0.25 mg and scale factor of 10 ppm (range and
    bandwidth fit, bias and noise fail as bought): its re-allocation is feasible; the
    verdict gives ε and η, and the reason the values assumed; η 1.37 µm lies beyond every
    route of the table (the rate table reaches 10 µm), which the route's reason says."""
    part = judged[2]["ST IIS3DWB"]
    assert part["usable"] and not part["meets"] and part["assumed"] == ["bias", "scale_factor"]
    assert "bias 250 µg assumed (stated by you, not the datasheet)" in part["reason"]
    assert part["verdict"].startswith("meets after calibration to ε ")
    assert "as bought: " in part["reason"] and "bias" in part["reason"]
    assert part["calibration_route"] is None
    assert "beyond published practice" in part["calibration_reason"]


def test_what_a_part_reaches_is_certified_and_near_the_limit(judged):
    """The ADXL357 cannot meet 1 °/s here: the smallest Δω* it reaches, with its figures
    fixed and every other tolerance at its technology limit, is the certified upper bound
    (1 % search): a Δω* 3 % above it is feasible in the joint grade, one 3 % below is not;
    the verdict gives it, in °/s, and the lever arm at which it would meet 1 °/s."""
    designs, _, parts = judged
    part = parts["ADI ADXL357"]
    best = part["best_rate_error_rad_s"]
    assert best > float(designs.rate_error[0]) and not part["usable"]
    assert "the smallest Δω* it reaches is" in part["verdict"] and "°/s" in part["verdict"]
    assert part["lever_arm_min_m"] > float(designs.lever_arm[0])
    fixed = fixed_tolerances(resolve(None), {"noise_density": 75 * UG,
                                             "bias": part["lines"][3]["part_si"],
                                             "scale_factor": 100e-6})
    assert smallest_rate_error(replace(designs, rate_error=best * 1.03), fixed) <= best * 1.03
    assert smallest_rate_error(replace(designs, rate_error=best * 0.97), fixed) > best * 0.97


def test_the_parts_command_leads_with_the_verdict(capsys):
    """On the built-in design no part is usable: exit 3 (as requirements and choose end
    when nothing works), the rows written, and, as choose says it, the closest real design
    at this layout and lever arm with what would change that."""
    assert main(["parts", "--format", "json"]) == 3
    captured = capsys.readouterr()
    rows = json.loads(captured.out)["parts"]
    assert all(set(CONTRACT) <= set(row) for row in rows) and not any(
        row["usable"] for row in rows)
    assert captured.err.startswith("gfimu-design: infeasible: no part meets the sheet here")
    data = json.loads(captured.out)  # no part that gives its error lines has 13.8 g of range
    assert data["closest"] is None and [c["change"] for c in data["changes"]] == ["range"]
    assert "a part with more range (the least any layout and lever arm tried needs): ≥ " \
        "13.83 g — but it breaks the catalogue" in captured.err
    assert main(["parts"]) == 3
    table = capsys.readouterr().out
    assert "verdict" in table and "cannot: range 13.8 g needed, part has 8 g" in table
