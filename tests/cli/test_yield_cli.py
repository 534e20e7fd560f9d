"""Issue 26 on the command line: ``--bound yield --yield P`` gives the yield sheet with its
certification, the joint sheet beside it and the worst unit as a witness; the yield's
options are refused, with the field and what was expected, wherever they would do nothing."""

from __future__ import annotations

import json

import pytest

from gfimu_design.cli import main
from gfimu_design.physics.witness import contract_problems, illegal, replay

REFUSED = {
    "a yield without the yield grade": (["requirements", "--yield", "0.99"],
                                        "--yield-fraction", "bound yield"),
    "a yield of 1": (["requirements", "--bound", "yield", "--yield", "1"],
                     "--yield-fraction", "at most 0.9999"),
    "a yield of 0": (["requirements", "--bound", "yield", "--yield", "0"],
                     "--yield-fraction", "positive"),
    "a model without the yield grade": (["requirements", "--yield-model", "uniform"],
                                        "--yield-model", "bound yield"),
    "a root-sum-square yield": (["requirements", "--bound", "yield", "--combination", "rss"],
                                "--combination", "worst with the yield bound"),
    "a verification of a yield": (["verify", "--bounds", "yield"], "--bounds",
                                  "certified by units of its own production model"),
    "a choice by yield": (["choose", "--bound", "yield"], "--bound", "requirements --bound yield"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_the_yields_options_are_refused_where_they_would_do_nothing(case, capsys):
    """One line naming the option and what was expected, exit status 2, nothing computed."""
    argv, option, expected = REFUSED[case]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert option in err and expected in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_requirements_by_yield_gives_the_certified_sheet_the_joint_beside_and_a_witness(
        capsys):
    """The JSON of ``requirements --bound yield``: the contract keys, a lower bound that
    clears P, the model as an object, the saving against the joint sheet, and the worst unit
    as a witness of the joint grade's contract, legal and replaying to its rate error."""
    assert main(["requirements", "--bound", "yield", "--yield", "99.73 %", "--format",
                 "json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["bound"] == "yield" and record["status"] == "optimal"
    assert record["yield_asked"] == pytest.approx(0.9973, rel=1e-12)
    assert record["yield_lower_bound"] >= 0.9973
    assert record["units_failing"] <= record["units_drawn"] * (1 - record["yield_estimate"]) + 0.5
    assert record["yield_model"]["distribution"] == "normal"
    # each line a ±3σ limit of its length: σ = t/3 for a scalar, the Rayleigh and Maxwell
    # quantiles of 99.73 % for a tilt or cross-axis vector and a position error (issue 36)
    assert record["yield_model"]["sigma_per_tolerance"] == pytest.approx(
        {"bias": 1 / 3, "scale_factor": 1 / 3, "cross_axis": 0.290752, "misalignment": 0.290752,
         "position": 0.265781}, rel=1e-5)
    assert record["screened_fraction"] == pytest.approx(1 - 0.9973002**30, rel=1e-5)
    assert record["joint_status"] == "optimal" and record["joint_cost_ratio"] <= 0.5
    assert len(record["yield_contributors"]) == 6
    assert len(record["yield_curve"]["yield"]) == len(record["yield_curve"]["rate_error_rad_s"])
    witness = record["witness"]
    assert contract_problems(witness) == [] and illegal(witness) == []
    assert replay(witness) == pytest.approx(record["worst_unit_rate_error_rad_s"], rel=1e-9)


@pytest.mark.slow
def test_an_infeasible_yield_says_why_and_gives_ways_out(capsys):
    """Δω* = 0.015 °/s: even the best achievable tolerances leave more units beyond it than
    P allows (an upper bound of the yield, checked on drawn units, not the surrogate's
    word); exit 3, one line of reason, and the joint grade's ways out, which suffice."""
    assert main(["requirements", "--bound", "yield", "--rate-error", "0.015 deg/s",
                 "--format", "json"]) == 3
    captured = capsys.readouterr()
    record = json.loads(captured.out)
    assert record["status"] == "infeasible"
    assert "best achievable tolerances meet Δω* on only" in record["reason"]
    assert "(95 %) against 0.9973 asked" in record["reason"]
    ways = {way["remedy"]: way for way in record["remedies"]}
    assert ways["rate_error"]["value_si"] > 0.015 * 3.14159 / 180
    assert "the joint grade's way out" in ways["rate_error"]["text"]
    assert "Warning" not in captured.err and len(captured.err.strip().splitlines()) == 1
