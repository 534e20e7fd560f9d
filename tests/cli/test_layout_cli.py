"""Issue 27 on the command line: ``optimise-layout`` prints the JSON contract (positions_m,
axes, cost, baseline_layout, baseline_cost, criterion), writes an array file the other
commands read back exactly, never replaces a file of the user's, and refuses what it cannot
search with the field named."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gfimu_design.cli import main
from gfimu_design.io.array_files import load_array

REFUSED = {
    "too few accelerometers": (["--accelerometers", "5"], "--accelerometers", "6 to 60"),
    "triads of ten": (["--accelerometers", "10", "--mount", "triad"], "--accelerometers",
                      "a multiple of 3"),
    "free axes for nine": (["--accelerometers", "9", "--axes", "free"], "--axes",
                           "radial axes for fewer than 12"),
    "a lever arm": (["--lever-arm", "30 mm"], "--lever-arm", "no --lever-arm"),
    "a layout": (["--layout", "nine"], "--layout", "no --layout"),
    "a housing of no shape": (["--housing", "60 mm"], "--housing", "cube"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_what_it_cannot_search_is_refused_naming_the_option(case, capsys):
    """One line naming the option and what was expected, exit status 2, nothing computed."""
    extra, option, expected = REFUSED[case]
    assert main(["optimise-layout", *extra]) == 2
    err = capsys.readouterr().err
    assert option in err and expected in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_the_contract_and_the_array_file(tmp_path, capsys):
    """Nine radial accelerometers in a 60 mm cube, no random start: the JSON keys of the
    contract; the array file is read back exactly (positions to 1e-15 m) and a second run
    replaces it (the tool's own), while a file of the user's at that path is refused and
    left as it was."""
    out = tmp_path / "nine.toml"
    argv = ["optimise-layout", "--accelerometers", "9", "--starts", "0", "--evaluations",
            "100", "--format", "json", "--out", str(out)]
    assert main(argv) == 0
    record = json.loads(capsys.readouterr().out)
    for key in ("positions_m", "axes", "cost", "baseline_layout", "baseline_cost",
                "criterion", "rate_directions", "crb_worst_component", "witness"):
        assert key in record
    assert record["baseline_layout"] == "nine" and record["criterion"] == "cost"
    array = load_array(out)
    np.testing.assert_allclose(array.positions, record["positions_m"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(array.axes, record["axes"], rtol=0, atol=1e-15)
    assert main(argv) == 0
    capsys.readouterr()
    mine = tmp_path / "mine.toml"
    mine.write_text("[array]\n# mine\n")
    assert main([*argv[:-1], str(mine)]) == 2
    assert "did not write" in capsys.readouterr().err
    assert mine.read_text() == "[array]\n# mine\n"


def test_the_report_says_what_the_cost_is_and_leaves_positions_to_the_plot(tmp_path):
    """Issue 39: the report names what its cost is, and writes no positions in metres, nor
    the witness, into its table (they are in the plot and the CSV)."""
    out = tmp_path / "report"
    assert main(["optimise-layout", "--accelerometers", "6", "--starts", "0", "--evaluations",
                 "50", "--report", str(out)]) == 0
    page = (out / "report.html").read_text("utf-8")
    assert "tolerance cost" in page and "lower is cheaper" in page
    results = page[page.index("<h2>Results</h2>"):page.index("<h2>Detail")]
    assert "positions" not in results and "witness" not in results and "<svg" in results
