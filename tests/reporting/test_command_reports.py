"""The reports commands write, as a buyer's colleague opens them (issue 39 item 1): the
decision first (the buy, or "nothing fits" with what would change that), then the sheet,
the inputs as the user typed them, the tables none wider than MAX_COLUMNS, developer detail
last; and in headless Chromium nothing overflows at 1280 px or on an A4 page, and no console
message appears."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.reporting.html_page import MAX_COLUMNS
from tests.io.test_characterize import RATE, UG, G, _log
from tests.reporting.test_browser import (
    A4_PRINTABLE_PX,
    CHROMIUM,
    chromium,
    console_messages,
    overflowing,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ORDER = str(EXAMPLES / "order.toml")
COMMANDS = {
    "buy": (["choose", "--config", ORDER, "--housing", "150 mm cube", "--no-builtin-catalogue",
             "--catalogue", str(EXAMPLES / "my_parts.toml")], 0, "Buy 6 × Example high-g part"),
    "nothing": (["choose", "--config", ORDER], 3, "Nothing fits as it stands: "),
    "parts": (["parts", "--config", str(EXAMPLES / "unit.toml"), "--lever-arm", "100 mm"], 3,
              "Nothing fits as it stands: no part meets the sheet here"),
    "requirements": (["requirements"], 0, "Not buildable as it stands: no catalogue part"),
    "characterize": (["characterize", "BENCH", "--range", "8 g"], 0,
                     "Worst axis y: noise density N"),
}
pytestmark = pytest.mark.slow  # each report is a command's whole run (7-15 s)


@pytest.fixture(scope="module")
def pages(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("command_reports")
    bench = folder / "bench.csv"  # two axes of 10 minutes, one with a bias random walk
    pd.DataFrame({"time [s]": np.arange(int(600 * RATE)) / RATE,
                  "x [g]": _log(600.0, 25 * UG, 20 * UG, 1) / G,
                  "y [mg]": _log(600.0, 60 * UG, 0.0, 2) / (1e-3 * G)}).to_csv(bench,
                                                                             index=False)
    written = {}
    for name, (argv, status, _) in COMMANDS.items():
        flag = "--out" if argv[0] == "characterize" else "--report"
        argv = [str(bench) if arg == "BENCH" else arg for arg in argv]
        assert main([*argv, flag, str(folder / name)]) == status, name
        written[name] = folder / name / "report.html"
    return written


@pytest.mark.parametrize("name", COMMANDS)
def test_each_report_leads_with_its_decision_then_the_inputs_as_typed(pages, name):
    page = pages[name].read_text(encoding="utf-8")
    lead = re.search(r'<p class="lead">(.*?)</p>', page, re.S)
    assert lead and lead.group(1).startswith(COMMANDS[name][2]), lead
    if name == "characterize":  # what the log says, then the read-outs, the entry last
        assert (page.index('<p class="lead">') < page.index("<h2>Read-outs, by axis</h2>")
                < page.index("<h2>Catalogue entry</h2>"))
        return
    assert (page.index('<p class="lead">') < page.index("<h2>Inputs, as typed</h2>")
            < page.index("<h2>Results</h2>") < page.index("<h2>Detail: every input resolved"))
    typed = page[page.index("<h2>Inputs, as typed</h2>"):page.index("<h2>Results</h2>")]
    assert "gfimu-design " + COMMANDS[name][0][0] in typed
    if "--housing" in COMMANDS[name][0]:
        assert "--housing &#39;150 mm cube&#39;" in typed  # as typed, quoted for a shell
    if COMMANDS[name][0][1:2] == ["--config"]:  # the file's own text, units as written
        config = Path(COMMANDS[name][0][2]).read_text(encoding="utf-8").strip()
        assert config.replace('"', "&#34;").replace("'", "&#39;") in typed


@pytest.mark.parametrize("name", COMMANDS)
def test_no_results_table_is_wider_than_max_columns(pages, name):
    page = pages[name].read_text(encoding="utf-8")
    results = page[page.find("<h2>Results</h2>"):]  # characterize's: the whole page
    for table in re.findall(r'<div class="scroll"><table>(.*?)</table>', results, re.S):
        header = table.split("</tr>")[0]
        assert header.count("<th>") <= MAX_COLUMNS, header


def test_the_chosen_designs_sheet_says_pass_or_fail_and_hides_the_tools_columns(pages):
    page = pages["buy"].read_text(encoding="utf-8")
    sheet = page[page.index('<h3 id="design_sheet">'):page.index('<h3 id="designs">')]
    assert "pass/fail" in sheet and ">pass<" in sheet
    assert "sheet_si" not in sheet and "given_si" not in sheet  # in the CSV, for tools


def test_nothing_fits_shows_no_empty_table_and_lists_the_change(pages):
    page = pages["nothing"].read_text(encoding="utf-8")
    designs = page[page.index('<h3 id="designs">'):page.index('<h3 id="designs_needing')]
    assert "<table" not in designs
    assert "designs</a>: none" in page
    assert "a part with more range" in page[:page.index("<h2>Inputs")]


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")
@pytest.mark.parametrize("name", COMMANDS)
def test_nothing_overflows_and_the_console_is_quiet(pages, tmp_path, name):
    page = pages[name]
    assert overflowing(page, tmp_path, 1280, print_layout=False) == "none"
    assert overflowing(page, tmp_path, A4_PRINTABLE_PX + 15, print_layout=True) == "none"
    dom = chromium(page, tmp_path / "profile", "--dump-dom")
    assert dom.returncode == 0 and console_messages(dom.stderr) == []
