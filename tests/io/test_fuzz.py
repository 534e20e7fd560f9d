"""Property-based fuzzing of what people type: quantities, sweep axes, TOML and CSV files.
Whatever the input, the answer is a value or one InputError (exit 2 with one line), never
another exception."""

import string

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gfimu_design.cli import main
from gfimu_design.errors import InputError
from gfimu_design.io.array_files import load_array
from gfimu_design.io.fields import FIELDS, axis
from gfimu_design.io.study_files import load_study
from gfimu_design.io.toml_files import load_toml
from gfimu_design.io.units import parse_quantity

FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])
UNIT_WORDS = ["m", "mm", "um", "s", "Hz", "rad", "deg", "rev", "rpm", "g", "mg", "ug", "ppm",
              "%", "rtHz", "arcsec", "/", "^", "*", "·", "sqrt(", ")", "√", "e", "-", "+", "."]
TYPED = st.lists(st.one_of(st.sampled_from(UNIT_WORDS), st.sampled_from(string.digits),
                           st.sampled_from(" :"), st.text(max_size=3)), max_size=12).map("".join)
TOML_VALUE = st.one_of(TYPED.map(lambda text: '"' + text.replace("\\", "").replace('"', "")
                                 + '"'),
                       st.integers(-10**6, 10**6).map(str), st.floats(allow_nan=False).map(repr),
                       st.just("[]"), st.just("true"), st.just("{}"), st.just('["six"]'))
KEYS = ["lever_arm", "omega_min", "rate_error", "omega_max", "specific_force", "layout",
        "array", "bound", "convention", "noise_sigmas", "lower", "upper", "fixed", "weight",
        "exponent", "wobble", "name", "title", "kind", "units", "seed", "workers"]
SECTIONS = ["[design]", "[tolerances.bias]", "[tolerances.position]", "[lever_arm_range]",
            "[study]", "[[tables]]", "[tables.design]", "[wobble]", ""]
TOML_TEXT = st.lists(st.one_of(st.sampled_from(SECTIONS),
                               st.tuples(st.sampled_from(KEYS), TOML_VALUE).map(
                                   lambda kv: f"{kv[0]} = {kv[1]}")), max_size=14).map(
    "\n".join)


@FUZZ
@given(text=st.one_of(TYPED, st.text(max_size=30)),
       field=st.sampled_from(sorted(FIELDS)))
def test_a_typed_quantity_is_a_value_or_one_input_error(text, field):
    try:
        value = parse_quantity(text, FIELDS[field].kind, field)
    except InputError as err:
        assert str(err).startswith(f"{field}: expected")
    else:
        assert isinstance(value, float)


@FUZZ
@given(text=st.lists(st.one_of(TYPED, st.just(":"), st.just("log")), max_size=6).map("".join),
       field=st.sampled_from(["lever_arm", "omega_min", "rate_error"]))
def test_a_sweep_axis_is_values_or_one_input_error(text, field):
    try:
        values = axis(text, field)
    except InputError:
        return
    assert values.ndim == 1 and values.size >= 1


@FUZZ
@given(body=st.one_of(st.binary(max_size=200), TOML_TEXT.map(str.encode)))
def test_any_toml_file_is_a_table_or_one_input_error(tmp_path, body):
    path = tmp_path / "x.toml"
    path.write_bytes(body)
    try:
        assert isinstance(load_toml(path), dict)
    except InputError as err:
        assert str(path) in str(err)


@FUZZ
@given(body=TOML_TEXT)
@pytest.mark.slow
def test_any_config_file_answers_with_a_documented_status(tmp_path, capsys, body):
    path = tmp_path / "c.toml"
    path.write_text(body, "utf-8")
    status = main(["requirements", "--config", str(path), "--format", "json"])
    out, err = capsys.readouterr()
    assert status in (0, 2, 3, 4)
    assert "Traceback" not in err and "internal error" not in err
    if status == 2:
        assert out == "" and err.count("\n") == 1


@FUZZ
@given(body=TOML_TEXT)
def test_any_study_file_loads_or_is_one_input_error(tmp_path, body):
    path = tmp_path / "s.toml"
    path.write_text(body, "utf-8")
    try:
        load_study(path)
    except InputError as err:
        assert str(path) in str(err)


CELL = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                 st.text(alphabet=string.printable, max_size=5), st.just(""))


@FUZZ
@given(header=st.lists(st.sampled_from(["x_m", "y_m", "z_m", "ex", "ey", "ez", "lambda_rad",
                                        "mu_rad", "w", ";"]), max_size=8),
       rows=st.lists(st.lists(CELL, max_size=8), max_size=8),
       separator=st.sampled_from([",", ";", "\t"]))
def test_any_csv_array_file_is_an_array_or_one_input_error(tmp_path, header, rows, separator):
    path = tmp_path / "a.csv"
    path.write_text("\n".join(separator.join(line) for line in [header, *rows]), "utf-8")
    try:
        array = load_array(path)
    except InputError as err:
        assert str(path) in str(err)
    else:
        assert array.size >= 6


@pytest.mark.parametrize("text", ["\ufeff[design]\nlever_arm = '50 mm'\n"])
def test_a_byte_order_mark_is_allowed(tmp_path, text):
    path = tmp_path / "c.toml"
    path.write_text(text, "utf-8")
    assert load_toml(path) == {"design": {"lever_arm": "50 mm"}}
