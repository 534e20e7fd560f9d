"""Quantities with units, as people type them at the CLI (issue: every quantity accepts units)."""

import math

import pytest

from gfimu_design.errors import InputError
from gfimu_design.io.units import (
    ACCELERATION,
    ANGLE,
    ANGULAR_ACCELERATION,
    ANGULAR_RATE,
    LENGTH,
    NOISE_DENSITY,
    RATIO,
    STANDARD_GRAVITY_M_S2,
    datasheet,
    parse_quantity,
)

G = STANDARD_GRAVITY_M_S2


@pytest.mark.parametrize("text, kind, si", [
    ("0.1 m", LENGTH, 0.1),
    ("10 mm", LENGTH, 0.01),
    ("10mm", LENGTH, 0.01),
    ("50 um", LENGTH, 50e-6),
    ("50 µm", LENGTH, 50e-6),
    ("5 rev/s", ANGULAR_RATE, 10 * math.pi),
    ("300 rpm", ANGULAR_RATE, 10 * math.pi),
    ("5 rps", ANGULAR_RATE, 10 * math.pi),  # as people write them (issue 12, item 6)
    ("2 dps", ANGULAR_RATE, 2 * math.pi / 180),
    ("20 G", ACCELERATION, 20 * G),
    ("1 in", LENGTH, 0.0254),
    ("2.5 inch", LENGTH, 0.0635),
    ("32 rad/s", ANGULAR_RATE, 32.0),
    ("0.5 deg/s", ANGULAR_RATE, 0.5 * math.pi / 180),
    ("100 deg/s^2", ANGULAR_ACCELERATION, 100 * math.pi / 180),
    ("1e-3 m/s^2", ACCELERATION, 1e-3),
    ("1e-3 m/s**2", ACCELERATION, 1e-3),
    ("1e-3 m/s/s", ACCELERATION, 1e-3),
    ("0.1 mg", ACCELERATION, 1e-4 * G),  # milli-g, an acceleration, not milligrams
    ("98 ug", ACCELERATION, 98e-6 * G),
    ("98 µg", ACCELERATION, 98e-6 * G),
    ("1 g", ACCELERATION, G),
    ("20 arcsec", ANGLE, 20 * math.pi / 180 / 3600),
    ("0.1 mrad", ANGLE, 1e-4),
    ("1000 ppm", RATIO, 1e-3),
    ("0.1 %", RATIO, 1e-3),
    ("50 ug/rtHz", NOISE_DENSITY, 50e-6 * G),
    ("50 µg/√Hz", NOISE_DENSITY, 50e-6 * G),
    ("50 ug/sqrt(Hz)", NOISE_DENSITY, 50e-6 * G),
    ("0.25", LENGTH, 0.25),  # a bare number is SI
    ("-3", LENGTH, -3.0),  # the sign is the relation's business, not the parser's
])
def test_parse(text, kind, si):
    assert parse_quantity(text, kind, "field") == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text, kind, why", [
    ("0.1 mg", LENGTH, "'mg' is not a unit of a length"),
    ("5 Hz", ANGULAR_RATE, "'Hz' is not a unit of an angular rate"),  # say rev/s
    ("20 arcsec", LENGTH, "is not a unit of a length"),
    ("10 furlong", LENGTH, "unknown unit 'furlong'"),
    ("ten mm", LENGTH, "a length such as"),
    ("", LENGTH, "a length such as"),
    ("1 m/", LENGTH, "unknown unit"),
])
def test_rejects(text, kind, why):
    with pytest.raises(InputError) as err:
        parse_quantity(text, kind, "lever_arm")
    assert str(err.value).startswith("lever_arm: expected ")
    assert why in str(err.value)
    assert isinstance(err.value, ValueError)


def test_datasheet_units():
    assert datasheet(98e-6 * G, ACCELERATION) == "98 µg"
    assert datasheet(2e-3 * G, ACCELERATION) == "2 mg"
    assert datasheet(20 * math.pi / 180 / 3600, ANGLE) == "20 arcsec"
    assert datasheet(50e-6, LENGTH) == "50 µm"
    assert datasheet(0.5 * math.pi / 180, ANGULAR_RATE) == "0.5 °/s"
    assert datasheet(1e-4, RATIO) == "100 ppm"
