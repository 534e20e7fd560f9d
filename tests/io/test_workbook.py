"""The requirement sheet as an .xlsx workbook (issue 12, item 1): the same numbers as the JSON,
every purchase line with its meaning, the ways out of an infeasible point, and the output
rules (nothing the tool did not write is replaced)."""

from __future__ import annotations

import json
from pathlib import Path

import openpyxl
import pytest

from gfimu_design.buying.purchase import PURCHASE_KEYS
from gfimu_design.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CONTRACT = ("measurement_range_m_s2", "noise_bandwidth_hz", "noise_sigmas", "accelerometers")


def _written(capsys, tmp_path, *argv):
    """(exit status, JSON record, workbook) of ``requirements --out book.xlsx``."""
    book = tmp_path / "book.xlsx"
    status = main(["requirements", *argv, "--no-joint-sheet", "--out", str(book),
                   "--format", "json"])
    out, err = capsys.readouterr()
    return status, json.loads(out), openpyxl.load_workbook(book), err


def _rows(sheet) -> dict[str, tuple]:
    """The rows of a worksheet by their key column."""
    header = [cell.value for cell in sheet[1]]
    at = header.index("key")
    return {row[at]: row for row in sheet.iter_rows(min_row=2, values_only=True)}


def test_workbook_holds_the_json_values_with_meanings(capsys, tmp_path):
    status, record, book, err = _written(capsys, tmp_path)
    assert status == 0 and "the sheet is in" in err
    assert book.sheetnames == ["Purchase specification", "Requirement", "All values"]
    requirement = _rows(book["Requirement"])
    for line in record["sheet"]:
        row = requirement[line["key"]]
        assert row[2] == pytest.approx(line["value_si"], rel=1e-15)  # openpyxl writes %.16g
        assert row[4] == line["meaning"] and row[5] == line["read_against"]
    everything = _rows(book["All values"])
    for key in (*CONTRACT, *PURCHASE_KEYS):
        value = record[key]  # numbers to openpyxl's %.16g; text (the rates covered) whole
        if isinstance(value, str):
            assert everything[key][2] == value and everything[key][3] is None, key
        else:
            assert everything[key][3] == pytest.approx(value, rel=1e-15), key
    assert "budget_used" not in everything  # always 100 % where the budget binds: not shown
    assert requirement["bias_m_s2"][1].endswith("µg")  # datasheet units beside SI
    assert book.properties.creator == "gfimu-design"


def purchase_lines(book) -> tuple[dict, dict]:
    """The purchase tab's header block (field -> value) and its lines (item -> row dict)."""
    rows = list(book["Purchase specification"].iter_rows(values_only=True))
    at = next(i for i, row in enumerate(rows) if row[0] == "item")
    header = {row[0]: row[1] for row in rows[1:at] if row[0]}
    lines = {}
    for row in rows[at + 1:]:
        if row[0] is None:
            break
        lines[row[0]] = dict(zip(rows[at], row))
    return header, lines


def assert_purchase_lines_hold(book, sheet: list[dict]) -> dict:
    """Every line of ``sheet`` on the purchase tab: its limit a number in its unit, never
    looser than the sheet's SI value and within 1 % of it (3 significant digits), or to
    more digits only where a passing part's figure sits between; a part's figure that
    passes lies on the right side of the printed limit. Returns the lines."""
    from gfimu_design.io.columns import COLUMNS
    from gfimu_design.io.units import datasheet_unit

    _, lines = purchase_lines(book)
    assert len(lines) == len(sheet)
    for entry in sheet:
        row = lines[COLUMNS[entry["key"]][0]]
        at_least = row["requirement"].startswith("≥")
        per = 1.0 if row["unit"] == "Hz" else datasheet_unit(entry["value_si"],
                                                            COLUMNS[entry["key"]][1])[1]
        limit = row["limit"] * per
        assert isinstance(row["limit"], (int, float)) and isinstance(row["quantity"], int)
        assert (limit >= entry["value_si"]) if at_least else (limit <= entry["value_si"])
        assert limit == pytest.approx(entry["value_si"], rel=1e-2)  # a unit of the 3rd digit
        if row["pass/fail"] == "pass":
            figure = row["chosen part's figure"]
            assert (figure >= row["limit"]) if at_least else (figure <= row["limit"])
    return lines


def test_the_first_tab_is_a_purchase_specification(capsys, tmp_path):
    """Issue 39 item 2: the header block to fill, the decision, one line per requirement
    with its quantity and its limit rounded the strict way, in datasheet units, as numbers;
    the tools' keys and SI values on the next tab, not here."""
    status, record, book, _ = _written(capsys, tmp_path)
    header, lines = purchase_lines(book)
    assert list(header) == ["Project", "Revision", "Date", "Author", "Approved by",
                            "Decision", "Made by"]
    assert header["Project"] is None and header["Date"] is not None
    assert header["Decision"].startswith(("buildable: ", "not buildable as it stands: "))
    assert_purchase_lines_hold(book, record["sheet"])
    assert {row["quantity"] for row in lines.values()} == {record["accelerometers"]}
    text = " ".join(str(cell) for row in book["Purchase specification"].iter_rows(
        values_only=True) for cell in row if cell is not None)
    for key in ("bias_m_s2", "misalignment_tol_rad", "paper", "worst"):
        assert key not in text  # for tools and developers: the next tab
    assert "input, as typed: command" in text and "gfimu-design requirements" in text


@pytest.mark.parametrize("value, at_least, printed", [
    (195.13, False, 195.0), (195.13, True, 196.0), (6.818, False, 6.81), (13.83, True, 13.9),
    (100.0, True, 100.0), (0.0009132, False, 0.000913), (84.13, False, 84.1),
    (1.0, False, 1.0), (999.99, True, 1000.0)])
def test_a_limit_is_rounded_the_strict_way(value, at_least, printed):
    from gfimu_design.io.workbook import strict_round

    assert strict_round(value, at_least) == printed


@pytest.mark.slow
def test_infeasible_workbook_lists_the_ways_out(capsys, tmp_path):
    status, record, book, _ = _written(capsys, tmp_path, "--config",
                                       str(EXAMPLES / "unit.toml"))
    assert status == 3 and record["status"] == "infeasible"
    ways = list(book["Ways out"].iter_rows(min_row=2, values_only=True))
    assert [row[3] for row in ways] == [way["key"] for way in record["remedies"]]
    assert [row[4] for row in ways] == [way["text"] for way in record["remedies"]]
    assert _rows(book["Requirement"])["reason"][1] == record["reason"]


def test_a_file_the_tool_did_not_write_is_refused(capsys, tmp_path):
    foreign = tmp_path / "theirs.xlsx"
    openpyxl.Workbook().save(foreign)  # a workbook, but not one of ours
    before = foreign.read_bytes()
    status = main(["requirements", "--out", str(foreign)])
    assert status == 2 and "did not write" in capsys.readouterr().err
    assert foreign.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["theirs.xlsx"]  # no leftovers


def test_its_own_workbook_is_replaced_and_other_names_refused(capsys, tmp_path):
    ours = tmp_path / "ours.xlsx"
    for lever_arm in ("0.1 m", "0.2 m"):
        assert main(["requirements", "--lever-arm", lever_arm, "--no-joint-sheet",
                     "--out", str(ours)]) == 0
    assert _rows(openpyxl.load_workbook(ours)["Requirement"])["lever_arm_m"][2] == 0.2
    assert main(["requirements", "--out", str(tmp_path / "sheet.xls")]) == 2
    assert ".xlsx" in capsys.readouterr().err


@pytest.mark.parametrize("text, message", [
    ('range_headroom = "-5 %"', "purchase.range_headroom: expected"),
    ('temperature_range = "90:85"', "purchase.temperature_range: expected"),
    ('temperature = "0:50"', "purchase.temperature: expected a key among"),
])
def test_config_purchase_section_errors_name_the_line(capsys, tmp_path, text, message):
    config = tmp_path / "unit.toml"
    config.write_text(f"[purchase]\n{text}\n")
    assert main(["requirements", "--config", str(config)]) == 2
    assert message in capsys.readouterr().err


def test_config_purchase_section_and_options_over_it(capsys, tmp_path):
    config = tmp_path / "unit.toml"
    config.write_text('[purchase]\nrange_headroom = "50 %"\ntemperature_range = "0:50"\n')
    argv = ["requirements", "--config", str(config), "--no-joint-sheet", "--format", "json"]
    assert main(argv) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["range_headroom"] == 0.5
    assert (record["temperature_low_c"], record["temperature_high_c"]) == (0.0, 50.0)
    assert record["measurement_range_m_s2"] == pytest.approx(1.5 * record[
        "force_parallel_m_s2"], rel=1e-15)
    assert main([*argv, "--temperature=-10:10"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert (record["temperature_low_c"], record["temperature_high_c"]) == (-10.0, 10.0)


def test_config_array_path_is_relative_to_the_file(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # not where examples/ is
    status = main(["requirements", "--config", str(EXAMPLES / "unit.toml"), "--bound", "paper",
                   "--no-joint-sheet", "--format", "json"])
    record = json.loads(capsys.readouterr().out)
    assert status == 3 and record["accelerometers"] == 6


FORMULAS = ["=2+3*7", "+1+1", "-1+1", "@SUM(A1)", "\t=1", "\r=1", '=HYPERLINK("http://x","y")']


QUICK_FORMULAS = ("=2+3*7", "\r=1")  # one of each way in; the others in the whole suite


@pytest.mark.parametrize("name", [
    pytest.param(f, id=repr(f), marks=() if f in QUICK_FORMULAS else pytest.mark.slow)
    for f in FORMULAS])
def test_text_a_user_typed_never_reaches_a_spreadsheet_as_a_formula(capsys, tmp_path, name,
                                                                     monkeypatch):
    """An array file named like a formula: the workbook holds it as a text cell (its XML has
    no <f> element at all), and a CSV gives it the OWASP prefix, a single quote."""
    import csv
    import io
    import shutil
    import zipfile

    array = f"{name.replace('/', '_')}.toml"  # typed as it is: the layout's name
    shutil.copy(EXAMPLES / "array.toml", tmp_path / array)
    monkeypatch.chdir(tmp_path)
    book = tmp_path / "book.xlsx"
    assert main(["requirements", f"--array={array}", "--bound", "paper", "--no-joint-sheet",
                 "--out", str(book), "--format", "json"]) in (0, 3)
    capsys.readouterr()
    with zipfile.ZipFile(book) as archive:
        sheets = [archive.read(n).decode() for n in archive.namelist() if "worksheets/" in n]
    assert sheets and not any("<f>" in xml or "<f " in xml for xml in sheets)
    texts = [c.value for s in openpyxl.load_workbook(book) for r in s.iter_rows() for c in r]
    # the name itself, as a text cell (XML reads a carriage return back as a line feed)
    assert array.strip() in [t.strip() for t in texts if isinstance(t, str)]
    main(["requirements", f"--array={array}", "--bound", "paper", "--no-joint-sheet",
          "--format", "csv"])
    out = capsys.readouterr().out
    fields = [f for row in csv.reader(io.StringIO(out, newline="")) for f in row]
    assert fields and not any(f.startswith(("=", "+", "-", "@", "\t", "\r")) and
                              not _number(f) for f in fields)


def _number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def test_a_report_csv_neutralises_text_and_leaves_numbers():
    """The rule on a table as a report writes it: text that would be a formula gets the
    quote, a carriage return inside becomes a (quoted) line feed, numbers stay numbers."""
    import io

    import pandas as pd

    from gfimu_design.io.spreadsheet_safety import neutralised_frame

    frame = pd.DataFrame({"part": ["=HYPERLINK(\"x\")", "ADXL355", "a\rb"],
                          "margin": [-1.5, 2.0, 3.0]})
    text = neutralised_frame(frame).to_csv(index=False)
    back = pd.read_csv(io.StringIO(text))
    assert back.part.tolist() == ["'=HYPERLINK(\"x\")", "ADXL355", "a\nb"]
    assert back.margin.tolist() == [-1.5, 2.0, 3.0] and frame.part[0].startswith("=")


def _edited(path: Path, how: str) -> None:
    """The buyer's edit of a workbook, saved as Excel or openpyxl would (the creator kept)."""
    book = openpyxl.load_workbook(path)
    if how == "a sheet of quotes":
        book.create_sheet("Quotes").append(("ADXL355", "42 EUR"))
    else:
        book["Requirement"]["E2"] = "checked by purchasing"
    book.save(path)


@pytest.mark.parametrize("how", ["a sheet of quotes", "a cell"])
def test_a_workbook_the_buyer_edited_is_never_replaced(capsys, tmp_path, how):
    """Its own workbook is replaced; once someone saved a change into it (the creator field
    stays), the run is refused with exit 6 and the file is left byte for byte."""
    book = tmp_path / "book.xlsx"
    argv = ["requirements", "--no-joint-sheet", "--out", str(book)]
    assert main(argv) == 0 and main(argv) == 0  # its own, unedited: replaced
    _edited(book, how)
    before = book.read_bytes()
    capsys.readouterr()
    assert main(argv) == 6
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "changed since" in err and book.read_bytes() == before


@pytest.mark.slow
def test_a_zip_bomb_named_like_its_workbook_is_refused_within_bounded_memory(capsys, tmp_path):
    """A file that claims to be the tool's workbook but decompresses past 50 MiB: refused
    (exit 6) after reading at most that much, not after filling the memory."""
    import resource
    import zipfile

    from gfimu_design.io.output_paths import WORKBOOK_FINGERPRINT

    bomb = tmp_path / "book.xlsx"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("docProps/core.xml", "<dc:creator>gfimu-design</dc:creator>")
        archive.writestr("docProps/custom.xml", f'<property name="{WORKBOOK_FINGERPRINT}" '
                                                f'pid="2"><vt:lpwstr>{"a" * 64}</vt:lpwstr>')
        with archive.open("xl/worksheets/sheet1.xml", "w") as part:
            for _ in range(400):
                part.write(bytes(1 << 20))  # 400 MiB of zeros, a few hundred kB packed
    assert bomb.stat().st_size < 2 * 2**20
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert main(["requirements", "--no-joint-sheet", "--out", str(bomb)]) == 6
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - peak < 200 * 1024  # kB
    assert "changed since" in capsys.readouterr().err


def test_the_first_tab_is_the_complete_buy_sheet(capsys, tmp_path):
    """Issue 24 item 5: the quantities of an order (accelerometers, points, B, k, the
    temperature span), each line's value also as a number in its datasheet unit (195.1 µg
    as 195.1…, 'µg'), the calibration route's reason, the maker and date, A4 print set-up."""
    _, record, book, _ = _written(capsys, tmp_path)
    rows = _rows(book["Requirement"])
    for key in ("accelerometers", "accelerometer_sites", "noise_bandwidth_hz", "noise_sigmas",
                "temperature_low_c", "temperature_high_c"):
        assert rows[key][2] == record[key]
    number, unit = rows["bias_m_s2"][6:8]
    assert unit == "µg" and number == pytest.approx(record["bias_m_s2"] / 9.80665e-6,
                                                    rel=1e-12)
    assert isinstance(rows["position_tol_m"][6], float) and rows["position_tol_m"][7] == "µm"
    assert rows["calibration_reason"][1] == record["calibration_reason"]
    assert rows["made_by"][1].startswith("gfimu-design ")
    sheet = book["Requirement"]
    assert str(sheet.page_setup.paperSize) == sheet.PAPERSIZE_A4  # 9, A4 in OOXML
    assert sheet.page_setup.orientation == "landscape" and sheet.print_title_rows == "$1:$1"


def test_a_control_character_a_user_typed_reaches_the_workbook_as_text(tmp_path):
    """Issue 37: a route named with a control character crashed the workbook writer; the
    cell now holds the name with U+FFFD in its place, and the workbook is written."""
    from openpyxl import load_workbook

    from gfimu_design.cli import main

    routes = tmp_path / "routes.toml"
    routes.write_text('[[route]]\nname = "our\\u0001tracker"\nmisalignment = { value = "1 '
                      'arcsec", basis = "V" }\nposition = { value = "1 um", basis = "V" }\n'
                      'limit = "tracker"\nsource = "our lab"\n', encoding="utf-8")
    out = tmp_path / "sheet.xlsx"
    assert main(["requirements", "--bound", "paper", "--routes", str(routes), "--out",
                 str(out)]) == 0
    cells = [cell.value for sheet in load_workbook(out) for row in sheet.iter_rows()
             for cell in row if isinstance(cell.value, str)]
    assert any("our\ufffdtracker" in text for text in cells)
    assert not any("\x01" in text for text in cells)


def test_a_sheet_no_part_builds_says_so_in_its_workbook(tmp_path, capsys):
    """The built-in design's sheet is not buildable as it stands: its workbook's first tab
    says so, read back with openpyxl, beside the status."""
    book = tmp_path / "order.xlsx"
    assert main(["requirements", "--out", str(book)]) == 0
    capsys.readouterr()
    rows = {row[3]: row[1] for row in openpyxl.load_workbook(book)["Requirement"]
            .iter_rows(min_row=2, values_only=True)}
    assert rows["buildable"] == "False"
    assert rows["buildable_reason"].startswith("no catalogue part meets every line of it")
