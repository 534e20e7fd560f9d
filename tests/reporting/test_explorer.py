"""A trade-off to explore (issue 39 item 3): ``sweep --report`` and a study's sweeps write a
page beside the report where moving a slider shows that point's sheet, range, cost and the
parts that meet it; tested in headless Chromium (Playwright driving Debian's chromium) by
moving the controls and reading the numbers against the table's own row."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest

import gfimu_design as g
from gfimu_design.buying.parts import check
from gfimu_design.buying.purchase import PurchaseTerms
from gfimu_design.cli import main
from gfimu_design.io.columns import COLUMNS
from gfimu_design.io.parts_catalogue import load_catalogues
from gfimu_design.io.units import datasheet
from gfimu_design.reporting.explorer import LINES, MAX_ROWS, explorable
from tests.reporting.test_browser import CHROMIUM, overflowing

ROOT = Path(__file__).resolve().parents[2]
SWEEP = ["--lever-arm", "5 mm:200 mm:12:log", "--omega-min", "1 rev/s:5 rev/s:3",
         "--rate-error", "2 deg/s"]


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "report"
    assert main(["sweep", *SWEEP, "--report", str(out), "--format", "json"]) == 3  # some
    return out  # points infeasible below the smallest lever arm: the report written whole


def test_sweep_report_links_its_explorer_and_the_manifest_names_it(report):
    page = (report / "report.html").read_text("utf-8")
    assert '<a href="explore_sweep.html">explore it</a>' in page
    manifest = json.loads((report / "manifest.json").read_text("utf-8"))
    assert manifest["tables"]["sweep"]["explorer"] == "explore_sweep.html"
    explorer = (report / "explore_sweep.html").read_text("utf-8")
    assert "<script src" not in explorer and "http" not in explorer  # self-contained


def test_what_is_explorable():
    table = pd.read_csv(ROOT / "reports" / "lever_arm_tradeoff" / "sweep.csv")
    assert explorable(table) and not explorable(table.head(1))
    assert not explorable(pd.concat([table] * (MAX_ROWS // len(table) + 1)))


def test_a_sweep_for_a_file_is_not_reported(tmp_path, capsys):
    assert main(["sweep", *SWEEP, "--out", str(tmp_path / "s.csv"), "--report",
                 str(tmp_path / "r")]) == 2
    assert "--report" in capsys.readouterr().err
    assert not (tmp_path / "s.csv").exists() and not (tmp_path / "r").exists()


def _expected(row: pd.Series) -> dict:
    """What the page must show for ``row``: its lines in datasheet units and the parts that
    meet its sheet as bought (buying.parts.check, in Python)."""
    designs = g.design_points({})
    meets = [part.name for part in load_catalogues()
             if check(part, row, designs, PurchaseTerms())["meets"]]
    return {"lines": [datasheet(float(row[key]), COLUMNS[key][1], 4) for key in LINES],
            "meet": ", ".join(meets) or "none"}


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")
def test_moving_the_sliders_shows_each_points_sheet_and_parts(report, tmp_path):
    from playwright.sync_api import sync_playwright

    table = pd.read_csv(report / "sweep.csv")
    levers, omegas = sorted(table.lever_arm_m.unique()), sorted(table.omega_min_rad_s.unique())
    errors: list[str] = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.on("console", lambda message: errors.append(message.text))
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.goto((report / "explore_sweep.html").as_uri())
        seen = set()
        for lever, omega in ((len(levers) - 1, 0), (len(levers) - 1, 2), (6, 1)):
            page.fill("#axis-lever_arm_m", str(lever))
            page.fill("#axis-omega_min_rad_s", str(omega))
            row = table[(table.lever_arm_m == levers[lever])
                        & (table.omega_min_rad_s == omegas[omega])].iloc[0]
            shown = [cell.text_content() for cell in page.query_selector_all("#sheet td")]
            assert page.text_content("#status") == row.status
            assert shown[2:] == _expected(row)["lines"]  # after range and cost
            assert page.text_content("#meet") == _expected(row)["meet"]
            assert page.text_content("#shown-lever_arm_m") == datasheet(
                levers[lever], COLUMNS["lever_arm_m"][1], 4)
            seen.add(tuple(shown))
        page.fill("#axis-lever_arm_m", "0")  # 5 mm: below the smallest feasible lever arm
        assert re.match(r"infeasible: ", page.text_content("#status"))
        browser.close()
    assert len(seen) == 3 and errors == []  # the numbers moved with the sliders
    assert overflowing(report / "explore_sweep.html", tmp_path, 1280, False) == "none"
