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
    assert len(namespace["catalogue"]) == 15 and "reallocation_status" in namespace["catalogue"]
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
    assert status == 3 and parts[0]["part"].startswith("Example") and len(parts) == 16  # no sheet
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
    """The three commands of "What to order": choose ranks the IIS3DWB on the six-unit at
    37.5 mm with the precision stage first (certified to 6.96 °/s, to 1 %: the search's own
    5 % sits below it), writes its report; parts at that size says the IIS3DWB meets after
    calibration; requirements writes the workbook."""
    import json

    from gfimu_design.cli import main

    monkeypatch.chdir(README.parent)
    text = README.read_text("utf-8")
    assert 'choose --config examples/order.toml --housing "100 mm cube"' in text
    out = tmp_path / "order"
    assert main(["choose", "--config", "examples/order.toml", "--housing", "100 mm cube",
                 "--report", str(out), "--format", "json"]) == 0
    first = json.loads(capsys.readouterr().out)["designs"][0]
    assert (first["part"], first["layout"], first["calibration_route"]) == (
        "ST IIS3DWB", "six", "precision two-axis stage")
    assert first["lever_arm_m"] == pytest.approx(0.0375, rel=1e-12)
    assert math.degrees(first["certified_upper_rad_s"]) == pytest.approx(6.96, rel=0.01)
    assert (out / "report.html").is_file() and (out / "designs.csv").is_file()
    assert main(["parts", "--config", "examples/order.toml", "--lever-arm", "37.5 mm",
                 "--report", str(tmp_path / "parts"), "--format", "json"]) == 0
    parts = {p["part"]: p for p in json.loads(capsys.readouterr().out)["parts"]}
    iis3dwb = parts["ST IIS3DWB"]  # ε 116″ here: the exchange's sheet, to its 1 % margin
    assert iis3dwb["verdict"].startswith("meets after calibration to ε ")
    assert math.degrees(iis3dwb["misalignment_tol_rad"]) * 3600 == pytest.approx(116, rel=0.02)
    assert main(["requirements", "--config", "examples/order.toml", "--lever-arm", "37.5 mm",
                 "--out", str(tmp_path / "order.xlsx")]) == 0
    assert (tmp_path / "order.xlsx").is_file()
