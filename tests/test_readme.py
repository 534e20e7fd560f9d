"""README.md's commands, and docs/python.md's Python example, run as written."""

import math
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.slow
def test_readme_python_example_runs():
    python = README.parent / "docs" / "python.md"
    blocks = re.findall(r"```python\n(.*?)```", python.read_text("utf-8"), re.DOTALL)
    assert blocks, "docs/python.md has no Python example"
    namespace = {}
    for block in blocks:
        exec(compile(block, str(python), "exec"), namespace)  # noqa: S102
    table = namespace["table"]
    assert len(table) == 40 and (table.status == "optimal").any() and set(table.bound) == {"tight"}
    sheet, ways = namespace["sheet"], namespace["ways_out"]
    assert sheet.status[0] == "infeasible" and {w["remedy"] for w in ways} >= {"lever_arm"}
    assert len(namespace["catalogue"]) == 14 and "reallocation_status" in namespace["catalogue"]
    grid, page = namespace["grid"], namespace["page"]
    assert len(grid) == 36 and set(grid.omega_min_rad_s.round(6)) == {6.283185, 18.849556,
                                                                      31.415927}
    assert "<th>my_margin</th>" in page  # render_html shows a column of the user's own
    proof = namespace["proof"]
    assert set(proof.bound) == {"paper"} and (proof.draws == "all").any()


def test_examples_run_as_the_tutorial_says(capsys, monkeypatch):
    """examples/unit.toml (with its array file) is infeasible in the default grade and lists
    its ways out; the parts check takes examples/my_parts.toml beside the built-in catalogue."""
    import json

    from gfimu_design.cli import main

    monkeypatch.chdir(README.parent)
    status = main(["requirements", "--config", "examples/unit.toml", "--format", "json",
                   "--no-joint-sheet"])
    data = json.loads(capsys.readouterr().out)
    assert status == 3 and data["accelerometers"] == 6 and data["remedies"]
    status = main(["parts", "--config", "examples/unit.toml", "--catalogue",
                   "examples/my_parts.toml", "--format", "json"])
    parts = json.loads(capsys.readouterr().out)["parts"]
    assert status == 3 and parts[0]["part"].startswith("Example") and len(parts) == 15  # no sheet
    status = main(["parts", "--config", "examples/unit.toml", "--lever-arm", "40 mm",
                   "--catalogue", "examples/my_parts.toml", "--format", "json"])
    captured = capsys.readouterr()
    parts = json.loads(captured.out)["parts"]  # step 4: the range rules out every part
    assert status == 3 and all(p["verdict"].startswith("cannot: range 528 g needed")
                               for p in parts)  # no part usable: infeasible, as choose
    assert "(528 g) rules out every part" in captured.err


def test_readme_test_command_is_what_ci_runs():
    """The README's set-up command for the tests is the one `.ci/run` runs (install, ruff,
    mypy, the whole suite), and the README names the quick loop."""
    ci = (README.parent / ".ci" / "run").read_text("utf-8")
    command = re.search(r"^python3 -m venv .*pytest -q$", ci, re.MULTILINE).group(0)
    text = README.read_text("utf-8")
    assert command.replace("pip install -q ", "pip install ") in text
    assert "ruff check ." in command and ".venv/bin/mypy" in command
    assert 'pytest -q -m "not slow"' in text


@pytest.mark.slow
def test_the_buyers_path_runs_as_the_readme_says(tmp_path, capsys, monkeypatch):
    """The commands of "What to order": choose ranks nothing on the datasheets alone and
    lists the IIS3DWB six-unit at 25 mm on the rate table apart with what it needs (bias ≤
    2.59 mg, scale factor ≤ 574 ppm, to 2 %: the bisection's 1 % and the search's own), and
    the closest backed design's single changes; with the README's example values
    stated, the buy is the IIS3DWB tetrahedron at 64.95 mm on the stage (certified 7.15
    °/s, to 1 %), its workbook passes every line the design gives; and parts at that layout
    and lever arm gives the same design field by field: route, verdict, certified bound,
    margin, ε and η (one computation: equal to 1e-12)."""
    import json

    import openpyxl

    from gfimu_design.cli import main
    from tests.io.test_workbook import assert_purchase_lines_hold

    monkeypatch.chdir(README.parent)
    text = README.read_text("utf-8")
    assumed = ["--assume", "ST IIS3DWB:bias=1 mg", "--assume", "ST IIS3DWB:scale_factor=0.03 %"]
    assert 'choose --config examples/order.toml --housing "100 mm cube"' in text
    assert ('--assume "ST IIS3DWB:bias=1 mg" --assume "ST IIS3DWB:scale_factor=0.03 %" '
            '--out buy.xlsx --report reports/order') in text
    assert 'parts --config examples/order.toml --layout tetrahedron --lever-arm "64.95 mm"' \
        in text
    base = ["choose", "--config", "examples/order.toml", "--housing", "100 mm cube"]
    assert main([*base, "--format", "json"]) == 3
    captured = capsys.readouterr()
    record = json.loads(captured.out)
    assert record["designs"] == [] and "buy" not in record
    apart = {(r["part"], r["layout"]): r for r in record["designs_needing_figures"]}
    six = apart["ST IIS3DWB", "six"]
    assert (six["lever_arm_m"], six["calibration_route"]) == (
        pytest.approx(0.025, rel=1e-12), "rate table, centripetal terms")
    assert six["needs"]["bias"] / 9.80665e-3 == pytest.approx(2.59, rel=0.02)
    assert six["needs"]["scale_factor"] == pytest.approx(574e-6, rel=0.02)
    assert "what would work, each alone: a looser Δω*" in captured.err
    out, book = tmp_path / "order", tmp_path / "buy.xlsx"
    assert main([*base, *assumed, "--out", str(book), "--report", str(out),
                 "--format", "json"]) == 0
    record = json.loads(capsys.readouterr().out)
    design = record["design"]
    assert record["buy"].startswith("buy 4 × ST IIS3DWB (STMicroelectronics;")
    assert (design["part"], design["layout"], design["calibration_route"]) == (
        "ST IIS3DWB", "tetrahedron", "precision two-axis stage")
    assert design["lever_arm_m"] == pytest.approx(0.06495, rel=1e-4)
    assert design["assumed"] == ["bias", "scale_factor"]
    assert math.degrees(design["certified_upper_rad_s"]) == pytest.approx(7.15, rel=0.01)
    first = record["designs"][0]
    assert {key: first[key] for key in ("part", "layout", "lever_arm_m", "calibration_route",
                                        "certified_upper_rad_s", "margin")} == {
        key: design[key] for key in ("part", "layout", "lever_arm_m", "calibration_route",
                                     "certified_upper_rad_s", "margin")}
    rows = list(openpyxl.load_workbook(book)["Requirement"].iter_rows(values_only=True))
    verdicts = [row[10] for row in rows[1:] if row[10] is not None]
    assert verdicts and set(verdicts) <= {"pass", "nobody gives it"} and "pass" in verdicts
    purchase = assert_purchase_lines_hold(openpyxl.load_workbook(book),
                                          design["requirement"]["sheet"])
    assert {row["pass/fail"] for row in purchase.values()} == set(verdicts)
    assert (out / "report.html").is_file() and (out / "design_sheet.csv").is_file()
    lever_arm = f"{design['lever_arm_m']!r} m"  # the design's own, to every digit
    assert main(["parts", "--config", "examples/order.toml", "--layout", "tetrahedron",
                 "--lever-arm", lever_arm, *assumed, "--format", "json"]) == 0
    parts = {p["part"]: p for p in json.loads(capsys.readouterr().out)["parts"]}
    iis3dwb = parts["ST IIS3DWB"]
    assert iis3dwb["verdict"].startswith(
        "meets after calibration on precision two-axis stage to ε ≤ 18 arcsec, η ≤ 60 µm")
    assert iis3dwb["calibration_route"] == design["calibration_route"]
    for key in ("certified_upper_rad_s", "margin"):
        assert iis3dwb[key] == pytest.approx(design[key], rel=1e-12), key
    sheet = {line["key"]: line["value_si"] for line in design["requirement"]["sheet"]}
    for key in ("misalignment_tol_rad", "position_tol_m"):
        assert iis3dwb[key] == pytest.approx(sheet[key], rel=1e-9), key
