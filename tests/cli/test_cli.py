"""The command line: the JSON contract, the formats, and bad input (one line, exit 2)."""

import csv
import io
import json
import math
import subprocess
import sys

import pytest

from gfimu_design.cli import main
from gfimu_design.errors import InputError
from gfimu_design.physics import accuracy


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def run_json(capsys, *argv):
    status, out, err = run(capsys, *argv, "--format", "json")
    assert status == 0, err
    return json.loads(out)


def test_region_json_contract(capsys):
    data = run_json(capsys, "region", "--lever-arm", "0.1 m", "--accel-error", "1e-4 m/s^2")
    assert data["omega_minmin_rad_s"] == pytest.approx(math.sqrt(3e-4 / 0.1), rel=1e-12)
    assert data["rate_error_opt_rad_s"] == pytest.approx(math.sqrt(3e-4 / 0.4), rel=1e-12)
    assert data["convention"] == "paper"
    assert data["lever_arm_m"] == 0.1 and data["accel_error_m_s2"] == 1e-4
    assert data["relative_error"] == 0.5


def test_region_curve(capsys):
    data = run_json(capsys, "region", "--lever-arm", "10 cm", "--accel-error", "0.1 mg",
                    "--curve", "0.01 deg/s:10 deg/s:7", "--convention", "exact")
    assert data["convention"] == "exact" and len(data["curve"]) == 7
    first = data["curve"][0]
    assert first["rate_error_rad_s"] == pytest.approx(math.radians(0.01), rel=1e-12)
    assert first["omega_lower_rad_s"] == pytest.approx(accuracy.region_lower_boundary(
        math.radians(0.01), data["accel_error_m_s2"], 0.1, convention="exact"), rel=1e-12)


def test_budget_json_contract(capsys):
    data = run_json(capsys, "budget", "--omega-min", "5 rev/s", "--rate-error", "0.5 deg/s",
                    "--lever-arm", "10 mm")
    expected = 2 / 3 * 10 * math.pi * 0.01 * math.radians(0.5)
    assert data["accel_error_budget_m_s2"] == pytest.approx(expected, rel=1e-12)
    assert data["convention"] == "paper"
    assert data["omega_min_rad_s"] == pytest.approx(10 * math.pi)


def test_installation_json_contract(capsys):
    """The worked example of (10) through the CLI: 43·ε + 2048·η."""
    data = run_json(capsys, "installation", "--specific-force", "9.81", "--omega-max",
                    "32 rad/s", "--lever-arm", "10 mm")
    assert round(data["misalignment_coeff_m_s2_per_rad"]) == 43
    assert data["position_coeff_per_s2"] == 2048.0
    assert data["bound"] == "paper" and data["angular_accel_rad_s2"] == 0.0


def test_example_defaults_are_the_worked_example(capsys):
    data = run_json(capsys, "example")
    assert data["lever_arm_m"] == 0.01 and data["omega_max_rad_s"] == 32.0
    assert round(data["misalignment_coeff_m_s2_per_rad"]) == 43
    assert data["accel_error_budget_m_s2"] == pytest.approx(
        accuracy.accel_error_budget(2 * math.pi, math.radians(1.0), 0.01), rel=1e-12)
    budget = data["accel_error_budget_m_s2"]
    assert data["position_tol_max_m"] * 2048.0 == pytest.approx(budget, rel=1e-12)


def test_table_shows_datasheet_units(capsys):
    status, out, _ = run(capsys, "budget", "--omega-min", "5 rev/s", "--rate-error",
                         "0.5 deg/s", "--lever-arm", "10 mm")
    assert status == 0
    assert "µg" in out and "°/s" in out and "m/s^2" in out and "paper" in out


def test_csv_is_one_header_and_rows(capsys):
    status, out, _ = run(capsys, "region", "--lever-arm", "0.1", "--accel-error", "1e-3",
                         "--curve", "0.001:1:5", "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(out)))
    assert status == 0 and len(rows) == 5
    assert {"omega_minmin_rad_s", "rate_error_rad_s", "omega_lower_rad_s", "convention"} <= set(
        rows[0])


BAD = [
    (["region", "--lever-arm", "-0.1 m", "--accel-error", "1e-3"], "--lever-arm"),
    (["region", "--lever-arm", "0", "--accel-error", "1e-3"], "--lever-arm"),
    (["region", "--lever-arm", "nan", "--accel-error", "1e-3"], "--lever-arm"),
    (["region", "--lever-arm", "inf", "--accel-error", "1e-3"], "--lever-arm"),
    (["region", "--lever-arm", "0.1 mg", "--accel-error", "1e-3"], "--lever-arm"),
    (["region", "--lever-arm", "0.1", "--accel-error", "-1e-3"], "--accel-error"),
    (["region", "--lever-arm", "0.1", "--accel-error", "1e-3", "--relative-error", "0"],
     "--relative-error"),
    (["region", "--lever-arm", "0.1", "--accel-error", "1e-3", "--curve", "1:0.1:5"], "--curve"),
    (["budget", "--omega-min", "0 rad/s", "--rate-error", "1e-3", "--lever-arm", "0.1"],
     "--omega-min"),
    (["budget", "--omega-min", "1", "--rate-error", "-1 deg/s", "--lever-arm", "0.1"],
     "--rate-error"),
    (["budget", "--omega-min", "5 Hz", "--rate-error", "1e-3", "--lever-arm", "0.1"],
     "--omega-min"),
    (["installation", "--specific-force", "-1", "--omega-max", "3", "--lever-arm", "0.1"],
     "--specific-force"),
    (["example", "--omega-max", "1 rev/s", "--omega-min", "2 rev/s"], "--omega-max"),
    (["region", "--lever-arm", "0.1", "--accel-error", "1e-3", "--bogus", "1"],
     "unrecognized arguments: --bogus"),
    (["region", "--accel-error", "1e-3"], "--lever-arm"),
    (["budget", "--omega-min", "1", "--rate-error", "1e-3", "--lever-arm", "0.1",
      "--convention", "nope"], "--convention"),
]


@pytest.mark.parametrize("argv, names", BAD)
def test_bad_input_is_one_line_exit_2(capsys, argv, names):
    status, out, err = run(capsys, *argv)
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("gfimu-design: error: ")
    assert names in err


def test_bad_input_through_the_installed_command_has_no_traceback():
    proc = subprocess.run([sys.executable, "-m", "gfimu_design", "budget", "--omega-min",
                           "1 mg", "--rate-error", "1e-3", "--lever-arm", "0.1"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip() == ("gfimu-design: error: --omega-min: expected an angular rate "
                                   "such as '32 rad/s', '5 rev/s' or '0.5 deg/s' ('mg' is not a "
                                   "unit of an angular rate), got '1 mg'")


def test_python_api_raises_the_same_message():
    with pytest.raises(InputError) as err:
        accuracy.accel_error_budget(1.0, 1e-3, -0.1)
    assert isinstance(err.value, ValueError)
    assert str(err.value) == "lever_arm: expected a positive finite value, got -0.1"
    assert err.value.describe("--lever-arm") == (
        "--lever-arm: expected a positive finite value, got -0.1")


@pytest.mark.slow
def test_a_long_run_says_so_up_front(capsys, monkeypatch):
    """Once the first tasks have taken PROBE_S, a run whose remaining tasks would take more
    than LONG_RUN_S says so, once, on stderr; a short one says nothing."""
    import time

    from gfimu_design.cli import progress

    def slow(item):
        time.sleep(0.01)
        return item

    monkeypatch.setattr(progress, "PROBE_S", 0.02)
    monkeypatch.setattr(progress, "LONG_RUN_S", 0.5)
    assert list(progress.Progress(None, "sweep").map(slow, range(200))) == list(range(200))
    err = capsys.readouterr().err
    assert err.count("h to go") == 1 and "sweep: about" in err
    monkeypatch.setattr(progress, "LONG_RUN_S", 3600.0)
    assert list(progress.Progress(None, "sweep").map(slow, range(20))) == list(range(20))
    assert "h to go" not in capsys.readouterr().err


@pytest.mark.parametrize("argv, suggestion", [
    (["requirements", "--layout", "sixx"], "did you mean 'six'?"),
    (["requirments"], "did you mean 'requirements'?"),
    (["requirements", "--lever-arn", "0.1"], "did you mean '--lever-arm'?"),
    (["verify", "--bound", "joint"], "did you mean '--bounds'?"),
])
def test_a_mistyped_name_gets_did_you_mean(capsys, argv, suggestion):
    """Issue 12, item 6: a mistyped command, option or layout name is a usage error (exit 2)
    whose one line ends with the nearest name; a name near nothing gets no suggestion."""
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1
    assert err.rstrip().endswith(suggestion)
    assert main(["requirements", "--zzz", "1"]) == 2
    assert "did you mean" not in capsys.readouterr().err


def test_ctrl_c_while_the_command_is_read_is_one_line(capsys, monkeypatch):
    """Ctrl-C before the command begins (while its parser is built): exit 130, one line."""
    import gfimu_design.cli as cli

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert cli.main(["requirements"]) == 130
    assert capsys.readouterr().err == "gfimu-design: interrupted\n"


@pytest.mark.parametrize("argv", [
    ["parts", "--temperature", "25:25", "--bound", "tight", "--format", "json"],
    ["requirements", "--limit", "position=1 um:inf", "--format", "json", "--no-joint-sheet"],
], ids=["parts over 0 °C", "an unbounded tolerance"])
def test_json_is_strict_json(capsys, argv):
    """No NaN or Infinity in the JSON contract (strict parsers reject them): a value that is
    not a finite number is null. parts over a span of 0 °C answers (it divided by zero)."""
    import json

    assert main(argv) in (0, 3)

    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")

    data = json.loads(capsys.readouterr().out, parse_constant=refuse)
    assert data
