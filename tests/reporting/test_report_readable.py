"""Reports a person can read (issue 12, items 3 and 5): a verdict up front, one-row tables
transposed, reasons and plots in datasheet units, the ways out of an infeasible point, one
Pareto front per group and a feasibility map, every seed and the executor in the manifest."""

from __future__ import annotations

import json
import re

import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.io.study_files import load_study
from gfimu_design.physics.installation import INSTALLATION_SEARCH_SEED
from gfimu_design.physics.worst_state_search import JOINT_SEARCH_SEED
from gfimu_design.reporting import html_page, plots
from gfimu_design.reporting.studies import run_study

INFEASIBLE_STUDY = """
[study]
name = "tight_spot"
title = "An infeasible point"

[[tables]]
name = "small"
kind = "allocation"
[tables.design]
lever_arm = "5 mm"
bound = "paper"

[[tables]]
name = "grid"
kind = "allocation"
[tables.design]
lever_arm = "5 mm:300 mm:6:log"
omega_min = "1 rev/s:5 rev/s:3"
omega_max = "5 rev/s"
bound = "paper"

[[tables]]
name = "proof"
kind = "verification"
units = 4
states = 10
adversarial = 50
seed = 123456789
bounds = ["paper"]
"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    study = folder / "tight_spot.toml"
    study.write_text(INFEASIBLE_STUDY)
    assert main(["run", str(study), "--out", str(folder / "out"), "--workers", "1",
                 "--quiet"]) == 3  # infeasible rows: the report is written, the exit says so
    return folder / "out"


def test_si_quantities_in_reasons_are_written_in_datasheet_units():
    text = ("the best achievable tolerances need 0.002403 m/s^2 against a budget of "
            "0.0007311 m/s^2; lever arm 0.005 m; ω* 12.57 rad/s; 1.2e-05 rad")
    assert html_page.in_datasheet_units(text) == (
        "the best achievable tolerances need 245 µg against a budget of 74.55 µg; lever arm "
        "5 mm; ω* 720.2 °/s; 2.475 arcsec")
    assert html_page.in_datasheet_units("range 3 mm of 2 m/s^2x") == "range 3 mm of 2 m/s^2x"


@pytest.mark.slow
def test_an_infeasible_point_shows_its_ways_out_in_datasheet_units(report):
    page = (report / "report.html").read_text(encoding="utf-8")
    verdicts = page[page.index("<h2>Decision</h2>"):page.index("<h2>Inputs")]
    assert "small</a>: infeasible: the best achievable tolerances need" in verdicts
    assert "m/s^2" not in verdicts  # in µg, not SI
    assert "Ways out, each alone" in verdicts
    assert re.search(r"<li>lever arm v 18\.\d+ mm: a lever arm of this works", verdicts)
    small = pd.read_csv(report / "small.csv")
    assert small.remedies.iloc[0].startswith("lever arm v 18.")


def test_one_row_tables_are_transposed_and_wide_ones_wrap(report):
    page = (report / "report.html").read_text(encoding="utf-8")
    small = page[page.index('<h3 id="small">'):page.index('<h3 id="grid">')]
    assert '<table class="lines">' in small and "<tr><th>lever arm v</th><td>5 mm</td></tr>" \
        in small
    assert "@media print" in page and "size: A4" in page


def test_seeds_are_whole_numbers_and_the_manifest_names_seeds_and_executor(report):
    page = (report / "report.html").read_text(encoding="utf-8")
    assert "<dt>seed</dt><dd>123456789</dd>" in page
    manifest = json.loads((report / "manifest.json").read_text())
    assert manifest["seeds"]["proof.seed"] == 123456789
    assert manifest["seeds"]["installation_search"] == INSTALLATION_SEARCH_SEED
    assert manifest["seeds"]["joint_search"] == JOINT_SEARCH_SEED  # both seeds: reproducible
    assert manifest["executor"] == {"executor": "local", "workers": 1}


@pytest.mark.slow
def test_a_two_quantity_sweep_draws_a_front_per_group_and_a_feasibility_map(report):
    table = run_study(load_study(report.parent / "tight_spot.toml"))["grid"]
    assert plots.varying(table) == ["omega_min_rad_s"]
    fronts = plots.pareto_plot(table)  # matplotlib keeps each text as an SVG comment
    for label in ("ω* = 360 °/s", "ω* = 1080 °/s", "ω* = 1800 °/s"):
        assert f"<!-- {label} -->" in fronts
    assert "Feasibility over lever arm and smallest rate ω*" in plots.feasibility_map(
        table, "omega_min_rad_s")
    page = (report / "report.html").read_text(encoding="utf-8")
    grid = page[page.index('<h3 id="grid">'):page.index('<h3 id="proof">')]
    assert grid.count("<svg") == 3  # budget split, Pareto fronts, feasibility map
    assert "error term, µg" in plots.budget_split_plot(table)  # datasheet units, not m/s²


def test_a_single_points_sheet_in_the_report_is_complete():
    """The committed procurement report's sheet: the count, the measurement range, the noise
    line, and each line's meaning and the datasheet figure to read it against (item 1)."""
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "reports" / "procurement_spinner" /
            "report.html").read_text(encoding="utf-8")
    sheet = page[page.index('id="sheet-requirements"'):page.index("<h2>Inputs")]
    for text in ("<th>accelerometers</th><td class=\"text\">6</td>",
                 "<th>measurement range, each accelerometer</th><td class=\"text\">33.42 g",
                 "<th>noise taken as k·σ</th>", "<th>read it against</th>",
                 "over -40 … 85 °C", "max (a guaranteed limit", "<th>joint sheet</th>"):
        assert text in sheet, text


@pytest.mark.slow
def test_a_matplotlibrc_where_the_run_starts_does_not_change_the_report(tmp_path):
    """Reports draw with the package's own style: a matplotlibrc in the current folder (one
    that asks for LaTeX, which is not installed, and red axes) neither breaks `run` nor
    changes a single figure."""
    import subprocess
    import sys
    from pathlib import Path

    study = Path(__file__).resolve().parents[2] / "studies" / "fig5_budget.toml"
    styled = tmp_path / "styled"
    styled.mkdir()
    (styled / "matplotlibrc").write_text("text.usetex: True\naxes.facecolor: red\n", "utf-8")
    figures = []
    for cwd in (styled, tmp_path):
        out = cwd / "report"
        done = subprocess.run([sys.executable, "-m", "gfimu_design", "run", str(study),
                               "--quiet", "--out", str(out)], cwd=cwd, capture_output=True,
                              text=True)
        assert done.returncode == 0, done.stderr
        html = (out / "report.html").read_text("utf-8")
        figures.append(re.findall(r"<svg.*?</svg>", html, re.DOTALL))
    assert figures[0] and figures[0] == figures[1]
