"""`requirements` and `sweep` on the command line: the JSON contract, exit statuses, files."""

import csv
import io
import json

import pandas as pd
import pytest

from gfimu_design.cli import main

CONTRACT = ("accel_error_budget_m_s2", "sensor_error_m_s2", "misalignment_tol_rad",
            "position_tol_m", "lever_arm_m", "status", "bound", "convention", "bias_m_s2",
            "scale_factor", "cross_axis", "noise_density_m_s2_per_rthz")


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_requirements_defaults_json_contract(capsys):
    """The default is the certified joint sheet (issue 23), and the JSON leads with it: its
    grade, what the grade is, the status and the sheet's lines; the certified upper bound is
    within Δω* and the witness attains at least 0.98 of it."""
    status, out, err = run(capsys, "requirements", "--format", "json")
    data = json.loads(out)
    assert status == 0 and err == ""
    assert set(CONTRACT) <= set(data)
    assert list(data)[:4] == ["bound", "grade", "status", "sheet"]
    assert data["bound"] == "joint" and "certified" in data["grade"]
    assert data["status"] == "optimal" and data["path"] == "exchange"
    assert 0.98 * data["rate_error_rad_s"] <= data["witness_rate_error_rad_s"] \
        <= data["certified_upper_rad_s"] <= data["rate_error_rad_s"]
    assert data["lever_arm_m"] == 0.1 and data["convention"] == "paper"
    sensor_and_installation = data["sensor_error_m_s2"] + data["installation_error_m_s2"]
    assert sensor_and_installation == pytest.approx(data["total_error_m_s2"], rel=1e-12)


@pytest.mark.parametrize("layout, lost", [("six", "cannot resolve the rate where ω_x = 0, "
                                                   "ω_y = 0, ω_z = 0"),
                                          ("tetrahedron", "resolve the rate in every direction")])
@pytest.mark.slow  # whole searches (5-8 s): the full suite's
def test_every_sheet_states_the_rates_it_covers(capsys, layout, lost):
    """Issue 27, item 3: the effective region (|ω_j| ≥ ω*, paper §2) and the directions the
    array's readings cannot resolve (the six-unit's det J ∝ ω_xω_yω_z), in the JSON and
    the text."""
    status, out, _ = run(capsys, "requirements", "--bound", "tight", "--layout", layout,
                         "--format", "json")
    covered = json.loads(out)["rate_directions"]
    assert status == 0 and "|ω_j| ≥ ω*" in covered and covered.endswith(lost)
    assert run(capsys, "requirements", "--bound", "tight", "--layout", layout)[1].count(lost) == 1
    status, out, _ = run(capsys, "parts", "--bound", "tight", "--layout", layout, "--format",
                         "json")
    assert status in (0, 3) and json.loads(out)["rate_directions"] == covered


def test_requirements_table_for_people(capsys):
    status, out, _ = run(capsys, "requirements", "--bound", "tight")
    assert status == 0
    for text in ("Requirement sheet", "µg", "ppm", "arcsec", "µm", "µg/√Hz", "tight"):
        assert text in out


@pytest.mark.slow
def test_requirements_infeasible_exit_3_with_reason(capsys):
    status, out, err = run(capsys, "requirements", "--bound", "paper", "--lever-arm", "5 mm",
                           "--format", "json")
    data = json.loads(out)
    assert status == 3 and data["status"] == "infeasible"
    assert err.startswith("gfimu-design: infeasible: the best achievable tolerances need")
    assert data["lever_arm_min_feasible_m"] > 0.005 and data["bias_m_s2"] is None
    # the joint grade's sheet, beside it, is feasible at this lever arm: the separate
    # maxima of the paper's grade are what make it infeasible
    assert data["joint_status"] == "optimal" and data["joint_bias_m_s2"] > 0


def test_requirements_with_lever_arm_range(capsys):
    status, out, _ = run(capsys, "requirements", "--lever-arm-range", "5 mm:300 mm",
                         "--size-cost", "100", "--format", "json")
    data = json.loads(out)
    assert status == 0 and data["path"] == "cvxpy_dpp"
    assert 0.005 <= data["lever_arm_m"] <= 0.3 and data["size_cost"] > 0


def test_requirements_from_toml_with_override(capsys, tmp_path):
    config = tmp_path / "unit.toml"
    config.write_text('[design]\nlever_arm = "150 mm"\ncombination = "rss"\n'
                      '[tolerances.position]\nfixed = "2 um"\n', encoding="utf-8")
    status, out, _ = run(capsys, "requirements", "--config", str(config), "--omega-min",
                         "3 rev/s", "--format", "json")
    data = json.loads(out)
    assert status == 0 and data["combination"] == "rss"
    assert data["lever_arm_m"] == pytest.approx(0.15) and data["position_tol_m"] == 2e-6
    assert data["omega_min_rad_s"] == pytest.approx(6 * 3.141592653589793)


@pytest.mark.parametrize("body, where", [
    ('[design]\nlever_arm = "0.1 mg"\n', ":2: design.lever_arm: expected a length"),
    ('[design]\nlever_armm = "0.1 m"\n', ": design.lever_armm: expected one of"),
    ('[desgn]\nlever_arm = "0.1 m"\n', ": [desgn]: expected a section among"),
    ('[design]\nlever_arm = 0.1 m\n', ": expected valid TOML ("),
    ('[tolerances.bias]\nlower = "1 mg"\nupper = "0.1 mg"\n',
     ":2: tolerances.bias.lower: expected a value <= bias.upper"),
    ('[tolerances.bias]\nfixd = "1 mg"\n', ": tolerances.bias.fixd: expected one of"),
    ('[tolerances.bogus]\nfixed = "1 mg"\n', ": [tolerances.bogus]: expected one of bias"),
])
def test_bad_toml_names_file_line_and_key(capsys, tmp_path, body, where):
    config = tmp_path / "bad.toml"
    config.write_text(body, encoding="utf-8")
    status, out, err = run(capsys, "requirements", "--config", str(config))
    assert status == 2 and out == "" and err.count("\n") == 1
    assert err.startswith(f"gfimu-design: error: {config}")
    assert where in err


@pytest.mark.parametrize("argv, names", [
    (["--limit", "bias=1 mg:0.1 mg"], "--limit bias (lower): expected a value <="),
    (["--cost", "bias=0"], "--cost bias (weight): expected a positive finite value"),
    (["--cost", "bias=-1"], "--cost bias (weight): expected a positive finite value"),
    (["--fix", "position=1 m"], "--fix position: expected a value within"),
    (["--fix", "position"], "--fix: expected NAME=VALUE"),
    (["--fix", "wobble=1"], "--fix wobble: expected one of bias"),
    (["--lever-arm-range", "0.2:0.1"], "--lever-arm-range: expected a value <="),
    (["--omega-max", "1 rev/s"], "--omega-max: expected a value >= omega_min"),
    (["--lever-arm", "5mm:200mm:10"], "--lever-arm: expected a length"),
    (["--noise-bandwidth", "0 Hz"], "--noise-bandwidth: expected a positive finite value"),
    (["--config", "/nonexistent/x.toml"], "/nonexistent/x.toml: expected an existing TOML"),
])
def test_requirements_bad_input_exit_2(capsys, argv, names):
    status, out, err = run(capsys, "requirements", *argv)
    assert status == 2 and out == "" and err.count("\n") == 1
    assert names in err


def _run_out(capsys, argv):
    """The standard output of a successful run."""
    assert main(argv) == 0
    return capsys.readouterr().out


def test_sweep_grid_csv_and_pareto(capsys, tmp_path):
    argv = ["sweep", "--lever-arm", "5 mm:200 mm:12:log", "--omega-min", "1 rev/s:3 rev/s:3",
            "--format", "csv"]
    status, out, err = run(capsys, *argv)
    rows = list(csv.DictReader(io.StringIO(out)))
    infeasible = sum(row["status"] == "infeasible" for row in rows)
    assert status == 3 and len(rows) == 36  # infeasible points: exit 3, the table whole
    assert f"infeasible: {infeasible} of 36 points" in err
    assert {"infeasible", "optimal"} == {row["status"] for row in rows}
    assert all(row["reason"] for row in rows if row["status"] == "infeasible")
    on_front = [row for row in rows if row["pareto"] == "True"]
    assert on_front and all(row["status"] == "optimal" for row in on_front)
    # with --out the rows stream to the file (in two local processes) and only counts print
    target = tmp_path / "out" / "sweep.csv"
    status, out, _ = run(capsys, *argv, "--out", str(target), "--workers", "2")
    counts = list(csv.DictReader(io.StringIO(out)))[0]
    assert status == 3 and counts["points"] == "36"
    assert counts["pareto_points"] == str(len(on_front))
    assert counts["infeasible_points"] == str(infeasible)
    assert main(argv) == 3
    pd.testing.assert_frame_equal(pd.read_csv(target), pd.read_csv(io.StringIO(
        capsys.readouterr().out)), check_exact=True, check_dtype=False)  # 0.0 reads as 0
    assert [p.name for p in target.parent.iterdir()] == ["sweep.csv"]  # no temporary left


def test_sweep_bad_axis(capsys):
    status, _, err = run(capsys, "sweep", "--lever-arm", "200 mm:5 mm:12")
    assert status == 2 and "--lever-arm: expected START:STOP:N" in err


def test_cube_refused_on_the_command_line(capsys):
    assert main(["requirements", "--layout", "cube"]) == 2
    err = capsys.readouterr().err
    assert "--layout: expected a geometry that observes ω_x², ω_y² and ω_z²" in err
    assert main(["array", "--layout", "cube", "--format", "json"]) == 0  # describing is fine
