"""The complete requirement sheet (issue 12, item 1): the measurement range covers every exact
reading of the envelope and a state attains it; the noise line, the counts and how each line
is read."""

import csv
import io
import json
import math

import numpy as np
import pytest

from gfimu_design.buying.purchase import (
    PURCHASE_KEYS,
    PurchaseTerms,
    purchase_record,
    read_against,
    sheet_lines,
)
from gfimu_design.cli import main
from gfimu_design.derivation.allocation import allocate
from gfimu_design.derivation.design_points import Designs
from gfimu_design.errors import InputError
from gfimu_design.physics.builtin_layouts import layout
from gfimu_design.physics.readings import Motion, readings

V, G = 0.05, 9.80665


def _designs(name, angular_accel=0.0, combination="worst"):
    convention = "paper" if name == "six" else "exact"
    return Designs(V, 12.0, 0.02, G, 30.0, angular_accel, convention=convention,
                   layout=layout(name), combination=combination)


@pytest.mark.parametrize("name", ["six", "nine", "tetrahedron"])  # cube: no rate
@pytest.mark.parametrize("angular_accel", [0.0, 200.0])
def test_measurement_range_covers_every_reading_and_is_attained(name, angular_accel):
    """No exact reading (1) of the nominal array at any state of the envelope exceeds F∥
    (sampled: 20 000 states on the envelope's spheres); with headroom 0 the range is F∥, and
    state built on the worst accelerometer (_worst_reading) attains it to 1e-9."""
    designs = _designs(name, angular_accel)
    row = allocate(designs).iloc[0]
    needed = purchase_record(row, designs, PurchaseTerms(range_headroom=0.0))
    range_ = needed["measurement_range_m_s2"]
    array = layout(name, V)
    motion = designs.envelope.sample(np.random.default_rng(3), 20_000, on_boundary=True)
    sampled = np.abs(readings(array, motion)).max()
    assert sampled <= range_ * (1 + 1e-12)
    attained = max(_worst_reading(array, i, designs) for i in range(array.size))
    assert attained == pytest.approx(range_, rel=1e-9)
    with_headroom = purchase_record(row, designs, PurchaseTerms(range_headroom=0.25))
    assert with_headroom["measurement_range_m_s2"] == pytest.approx(1.25 * range_, rel=1e-15)


def _worst_reading(array, i, designs):
    """|reading| of accelerometer i at the state that adds every term of F∥ at its largest:
    ω along the eigenvector of the quadratic form (ω·e)(ω·p) − (p·e)ω² of largest |eigenvalue|
    s·λ, W0 along s·e, ω̇ along s·(p × e)."""
    p, e = array.positions[i], array.axes[i]
    form = (np.outer(e, p) + np.outer(p, e)) / 2 - (p @ e) * np.eye(3)
    values, vectors = np.linalg.eigh(form)
    j = int(np.argmax(np.abs(values)))
    sign = np.sign(values[j])
    axis = np.cross(p, e)
    alpha = (sign * axis / np.linalg.norm(axis) * float(designs.angular_accel[0])
             if np.linalg.norm(axis) > 1e-12 else np.zeros(3))
    motion = Motion(sign * G * e, vectors[:, j] * float(designs.omega_max[0]), alpha)
    return abs(float(readings(array, motion)[0, i]))


def test_noise_line_and_counts():
    designs = _designs("tetrahedron")
    row = allocate(designs).iloc[0]
    record = purchase_record(row, designs, PurchaseTerms())
    assert set(PURCHASE_KEYS) == set(record)
    assert (record["accelerometers"], record["accelerometer_sites"]) == (12, 4)
    sigma = row.noise_density_m_s2_per_rthz * math.sqrt(record["noise_bandwidth_hz"])
    assert record["noise_sigma_m_s2"] == pytest.approx(sigma, rel=1e-15)
    assert record["noise_k_sigma_m_s2"] == pytest.approx(
        row.noise_density_m_s2_per_rthz * row.noise_gain_rthz, rel=1e-12)
    six = _designs("six")
    six_record = purchase_record(allocate(six).iloc[0], six, PurchaseTerms())
    assert (six_record["accelerometers"], six_record["accelerometer_sites"]) == (6, 6)


def test_each_line_says_what_to_read_it_against():
    designs = _designs("six")
    row, terms = allocate(designs).iloc[0], PurchaseTerms(0.25, -20.0, 60.0)
    lines = sheet_lines(row, designs, terms, purchase_record(row, designs, terms))
    by_key = {line["key"]: line for line in lines}
    assert by_key["bias_m_s2"]["read_against"].startswith("max")
    assert "-20 … 60 °C" in by_key["bias_m_s2"]["meaning"]
    assert by_key["noise_density_m_s2_per_rthz"]["read_against"].startswith("typ")
    assert "calibration report" in by_key["position_tol_m"]["read_against"]
    assert read_against("scale_factor", "rss", 3.0).startswith("a ±3σ limit")
    assert len(set(line["meaning"] for line in lines)) == len(lines)  # no line repeats another


@pytest.mark.parametrize("fields, field", [
    ({"range_headroom": -0.1}, "range_headroom"), ({"range_headroom": math.nan}, "range_headroom"),
    ({"temperature_low_c": 50.0, "temperature_high_c": 20.0}, "temperature_range"),
    ({"temperature_low_c": -300.0}, "temperature_range"),
])
def test_bad_purchase_terms_name_their_field(fields, field):
    with pytest.raises(InputError) as err:
        PurchaseTerms(**fields)
    assert err.value.field == field


def test_requirements_json_has_the_complete_sheet(capsys):
    status = main(["requirements", "--format", "json", "--no-joint-sheet",
                   "--range-headroom", "50 %", "--temperature=-20 degC:60 degC"])
    data = json.loads(capsys.readouterr().out)
    assert status == 0
    assert data["measurement_range_m_s2"] == pytest.approx(1.5 * data["force_parallel_m_s2"])
    assert (data["noise_bandwidth_hz"], data["noise_sigmas"], data["accelerometers"]) == \
        (100.0, 3.0, 6)
    assert (data["temperature_low_c"], data["temperature_high_c"]) == (-20.0, 60.0)
    assert [line["key"] for line in data["sheet"]][:2] == ["measurement_range_m_s2", "bias_m_s2"]


@pytest.mark.parametrize("argv, option", [
    (["--temperature", "cold:hot"], "--temperature"),
    (["--temperature", "60:-20"], "--temperature"),
    (["--range-headroom", "20 mm"], "--range-headroom"),
    (["--range-headroom", "2000 %"], "--range-headroom"),
])
def test_bad_purchase_options_one_message(capsys, argv, option):
    status = main(["requirements", "--no-joint-sheet", *argv])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and option in err and "Traceback" not in err


def test_csv_row_leaves_the_lists_to_json(capsys):
    main(["requirements", "--format", "csv", "--no-joint-sheet"])
    header, row = csv.reader(io.StringIO(capsys.readouterr().out))
    assert "measurement_range_m_s2" in header and "sheet" not in header
    assert len(header) == len(row)
