"""README.md's Python example runs as written."""

import math
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.slow
def test_readme_python_example_runs():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text("utf-8"), re.DOTALL)
    assert blocks, "README.md has no Python example"
    namespace = {}
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)  # noqa: S102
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
    assert status == 0 and all(p["verdict"].startswith("cannot: range 528 g needed")
                               for p in parts)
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
    """The commands of "What to order": choose ranks nothing on the datasheets alone (no
    part whose datasheet gives its noise, bias and scale factor meets 10 °/s) and lists the
    IIS3DWB six-unit at 37.5 mm on the precision stage apart with what it needs (bias ≤ 2.23
    mg, scale factor ≤ 386 ppm, to 2 %: the bisection's 1 % and the search's own); with
    the README's example values stated, that design is first (certified to 8.57 °/s, to
    1 %), marked assumed, and its report written; parts at that size says the IIS3DWB
    meets after calibration; requirements writes the workbook."""
    import json

    from gfimu_design.cli import main

    monkeypatch.chdir(README.parent)
    text = README.read_text("utf-8")
    assumed = ["--assume", "ST IIS3DWB:bias=1 mg", "--assume", "ST IIS3DWB:scale_factor=0.03 %"]
    assert 'choose --config examples/order.toml --housing "100 mm cube"' in text
    assert '--assume "ST IIS3DWB:bias=1 mg" --assume "ST IIS3DWB:scale_factor=0.03 %"' in text
    base = ["choose", "--config", "examples/order.toml", "--housing", "100 mm cube"]
    assert main([*base, "--format", "json"]) == 3
    record = json.loads(capsys.readouterr().out)
    assert record["designs"] == []
    apart = {(r["part"], r["layout"]): r for r in record["designs_needing_figures"]}
    six = apart["ST IIS3DWB", "six"]
    assert (six["lever_arm_m"], six["calibration_route"]) == (
        pytest.approx(0.0375, rel=1e-12), "precision two-axis stage")
    assert six["needs"]["bias"] / 9.80665e-3 == pytest.approx(2.23, rel=0.02)
    assert six["needs"]["scale_factor"] == pytest.approx(386e-6, rel=0.02)
    out = tmp_path / "order"
    assert main([*base, *assumed, "--report", str(out), "--format", "json"]) == 0
    first = json.loads(capsys.readouterr().out)["designs"][0]
    assert (first["part"], first["layout"], first["calibration_route"]) == (
        "ST IIS3DWB", "six", "precision two-axis stage")
    assert first["lever_arm_m"] == pytest.approx(0.0375, rel=1e-12)
    assert first["assumed"] == ["bias", "scale_factor"]
    assert math.degrees(first["certified_upper_rad_s"]) == pytest.approx(8.57, rel=0.01)
    assert (out / "report.html").is_file() and (out / "designs.csv").is_file()
    assert main(["parts", "--config", "examples/order.toml", "--lever-arm", "37.5 mm",
                 *assumed, "--report", str(tmp_path / "parts"), "--format", "json"]) == 0
    parts = {p["part"]: p for p in json.loads(capsys.readouterr().out)["parts"]}
    iis3dwb = parts["ST IIS3DWB"]  # ε 124″ here: the exchange's sheet, to its 1 % margin
    assert iis3dwb["verdict"].startswith("meets after calibration to ε ")
    assert math.degrees(iis3dwb["misalignment_tol_rad"]) * 3600 == pytest.approx(124, rel=0.02)
    assert parts["ADI ADXL355"]["verdict"].startswith("cannot tell: needs scale factor ≤ ")
    assert main(["requirements", "--config", "examples/order.toml", "--lever-arm", "37.5 mm",
                 "--out", str(tmp_path / "order.xlsx")]) == 0
    assert (tmp_path / "order.xlsx").is_file()
