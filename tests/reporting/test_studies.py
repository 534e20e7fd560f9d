"""Studies and reports: the committed reports never go stale, the HTML is self-contained and
escapes user text, writes are atomic, bad study files are refused with file, line and key."""

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.joint_allocation import TARGET_MARGIN
from gfimu_design.errors import InputError
from gfimu_design.io.study_files import load_study, table_spec
from gfimu_design.physics.worst_state_search import RTOL
from gfimu_design.reporting import html_page, report_folder
from gfimu_design.reporting.studies import run_study, run_table
from tests.terminal import on_a_terminal

ROOT = Path(__file__).resolve().parents[2]
STUDIES = sorted((ROOT / "studies").glob("*.toml"))
CLOSED_FORM_RTOL = 1e-9
"""Golden values computed in closed form or from seeded draws (Table 1, Figs. 3-5, the
allocation's KKT solution, ``verify``'s random and adversarial statistics): exact arithmetic,
which CPUs, BLAS builds and numpy's SIMD kernels change only in the last bits of a double;
1e-9 leaves room for a rate error taken as a small difference of large readings."""
JOINT_RTOL = TARGET_MARGIN + RTOL
"""Golden values that come from the joint grade's exchange and branch-and-bound (``joint_*``
columns, rows of bound ``joint``, a verification's ``witness`` and ``all`` rows, a table
derived in the joint grade): the exchange accepts a sheet once its worst state lies within
TARGET_MARGIN of its aim, and the search closes its gap only to RTOL, so the states it adds,
and with them the sheet, can move by that much (relative) from one CPU to another (seen:
2.5e-5 on an AMD EPYC and 4.5e-5 on another machine, where this allows 8e-3)."""
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def test_every_study_has_its_committed_report_and_no_report_is_orphaned():
    names = {load_study(path).name for path in STUDIES}
    assert names == {p.name for p in (ROOT / "reports").iterdir() if p.is_dir()}
    assert {"table1_fig4", "fig3_region", "fig5_budget", "worked_example_10",
            "lever_arm_tradeoff", "procurement_spinner"} <= names


def _joint_rows(frame: pd.DataFrame, joint_table: bool) -> np.ndarray:
    """Which rows of a golden table hold values of the joint grade's search or of the yield
grade's (JOINT_RTOL: its units' worst cases are searched to RTOL; its counts of failing
units are decided with margins far above rounding, and the seeds fix its draws)."""
    rows = np.full(len(frame), joint_table)
    if "bound" in frame:  # a yield sheet starts from the joint search's state, and its
        rows |= frame["bound"].isin(("joint", "yield")).to_numpy()  # units' searches to RTOL
    if "draws" in frame:  # a verification's witness comes from the joint worst case's search
        rows |= frame["draws"].isin(("witness", "all")).to_numpy()
    return rows


def _numbers_match(fresh: str, committed: str, rtol: float) -> bool:
    """Text that says the same with its numbers within ``rtol`` and half a unit of the last
    digit printed (a verdict "met with 4.17× margin" from the joint grade)."""
    if NUMBER.sub("#", fresh) != NUMBER.sub("#", committed):
        return False
    for a, b in zip(NUMBER.findall(fresh), NUMBER.findall(committed)):
        digits = b.lower().split("e")[0]
        last = 10.0 ** -(len(digits.split(".")[1]) if "." in digits else 0)
        scale = 10.0 ** int(b.lower().split("e")[1]) if "e" in b.lower() else 1.0
        if abs(float(a) - float(b)) > rtol * abs(float(b)) + 0.5 * last * scale * (1 + rtol):
            return False
    return True


def _assert_frames_match(fresh: pd.DataFrame, committed: pd.DataFrame, where: str,
                         joint_table: bool = False):
    """Every column of ``fresh`` as ``committed``, each number at the precision of the
    method that made it: JOINT_RTOL in ``joint_*`` columns and joint rows, else
    CLOSED_FORM_RTOL; text exactly, but for the numbers it quotes in joint rows."""
    assert list(fresh.columns) == list(committed.columns), where
    assert len(fresh) == len(committed), where
    joint_rows = _joint_rows(committed, joint_table)
    for column in fresh.columns:
        a, b = fresh[column], committed[column]
        rtol = np.where(joint_rows | column.startswith("joint_"), JOINT_RTOL, CLOSED_FORM_RTOL)
        if pd.api.types.is_numeric_dtype(b) and not pd.api.types.is_bool_dtype(b):
            a, b = a.to_numpy(float), b.to_numpy(float)
            same = (np.isnan(a) & np.isnan(b)) | (np.abs(a - b) <= rtol * np.abs(b))
            assert same.all(), (f"{where}: {column} rows {np.flatnonzero(~same).tolist()}: "
                                f"{a[~same].tolist()} against {b[~same].tolist()}")
        else:
            a, b = a.fillna("").astype(str).tolist(), b.fillna("").astype(str).tolist()
            same = [x == y or (r > CLOSED_FORM_RTOL and _numbers_match(x, y, r))
                    for x, y, r in zip(a, b, rtol)]
            assert all(same), f"{where}: {column}: {a} against {b}"


def _derived_in_the_joint_grade(study, csv_name: str) -> bool:
    """Whether the study table behind ``csv_name`` (``NAME.csv``, ``NAME_sheet.csv``) is
    derived in the joint grade as a whole (a parts table checked against a joint sheet)."""
    for table in study.tables:
        if csv_name in (f"{table.name}.csv", f"{table.name}_sheet.csv"):
            grid = table.params.get("grid")
            return grid is not None and grid.settings["bound"] == "joint"
    return False


def test_golden_comparison_takes_each_column_at_its_methods_precision():
    """The comparison itself: a joint value off by 0.5 % passes, off by 2 % fails; a
    closed-form value off by 1e-8 fails; a verdict's printed digits are read as numbers."""
    committed = pd.DataFrame({"bound": ["tight", "joint"], "draws": ["random", "random"],
                              "bias_m_s2": [1.0, 2.0], "verdict": ["met with 4.17× margin",
                                                                   "met with 1.02× margin"]})
    near = committed.assign(bias_m_s2=[1.0, 2.0 * 1.005], verdict=["met with 4.17× margin",
                                                                   "met with 1.03× margin"])
    _assert_frames_match(near, committed, "near")
    for bias, verdict in (([1.0, 2.0 * 1.02], committed.verdict),
                          ([1.0 + 1e-8, 2.0], committed.verdict),
                          ([1.0, 2.0], ["met with 4.18× margin", "met with 1.02× margin"]),
                          ([1.0, 2.0], ["met with 4.17× margin", "met with 1.06× margin"])):
        with pytest.raises(AssertionError):
            _assert_frames_match(committed.assign(bias_m_s2=bias, verdict=list(verdict)),
                                 committed, "far")


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
@pytest.mark.slow
def test_committed_reports_are_current(path, tmp_path):
    """Regenerate each study and compare every CSV with the committed one, each value at
    its method's precision (CLOSED_FORM_RTOL, JOINT_RTOL)."""
    study = load_study(path)
    out = report_folder.write_report(study, run_study(study), tmp_path / study.name)
    committed = ROOT / "reports" / study.name
    fresh_csvs = sorted(p.name for p in out.glob("*.csv"))
    assert fresh_csvs == sorted(p.name for p in committed.glob("*.csv"))
    for name in fresh_csvs:
        _assert_frames_match(pd.read_csv(out / name), pd.read_csv(committed / name),
                             f"{study.name}/{name}", _derived_in_the_joint_grade(study, name))
    manifest = json.loads((committed / "manifest.json").read_text(encoding="utf-8"))
    assert manifest["study"]["name"] == study.name and manifest["version"]


def test_table_1_study_is_the_papers_table_1():
    """The committed Table 1 report matches the printed Table 1 within 0.1 %."""
    from tests.physics.test_paper_numbers import TABLE_1, TABLE_1_RTOL

    table = pd.read_csv(ROOT / "reports" / "table1_fig4" / "table1.csv")
    np.testing.assert_allclose(np.degrees(table.omega_minmin_rad_s),
                               [printed for _, printed in TABLE_1], rtol=TABLE_1_RTOL)


def test_html_is_self_contained(tmp_path):
    html = (ROOT / "reports" / "lever_arm_tradeoff" / "report.html").read_text("utf-8")
    assert html.count("<svg") == 8 and "<style>" in html  # 7 plots and the sheet's contributors
    for forbidden in ("<script", "<link", "<img", "@import", "<iframe"):
        assert forbidden not in html
    assert re.findall(r"url\((?!#)", html) == []  # only in-page references (SVG clip paths)
    external = re.findall(r"(?:src|href)\s*=\s*[\"']?(?:https?:)?//", html)
    assert external == []
    # the only URLs are XML namespace names, which browsers never fetch
    assert set(re.findall(r"https?://[^\"' >]+", html)) <= {
        "http://www.w3.org/2000/svg", "http://www.w3.org/1999/xlink"}


def test_user_text_is_escaped(tmp_path):
    study_file = tmp_path / "evil.toml"
    study_file.write_text('[study]\ntitle = "<script>alert(1)</script>"\n'
                          'notes = "a < b & <b>bold</b>"\n'
                          '[[tables]]\nname = "t"\nkind = "budget"\nlever_arm = "0.1 m"\n'
                          'omega_min = "1 rad/s"\nrate_error = "0.01 rad/s"\n', "utf-8")
    assert main(["run", str(study_file), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    html = (tmp_path / "out" / "report.html").read_text("utf-8")
    assert "<script>" not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "a &lt; b &amp; &lt;b&gt;bold&lt;/b&gt;" in html


def test_report_from_notebook_dataframes():
    """Python API parity: tables computed in a notebook make a report without a study file."""
    spec = table_spec("split", "allocation", {"design": {"lever_arm": "20 mm:200 mm:6:log",
                                                              "bound": "paper"}})
    frame = run_table(spec)
    budget = run_table(table_spec("fig5", "budget", {
        "lever_arm": "0.1 m", "omega_min": ["1 rad/s", "10 rad/s"],
        "rate_error": "1e-3 rad/s:1e-1 rad/s:5:log"}))
    html = html_page.render_html("From a notebook", {"split": ("allocation", frame),
                                                  "fig5": ("budget", budget)})
    assert html.count("<svg") == 3  # budget split, Pareto front, Fig. 5
    assert "From a notebook" in html and "split" in html


def test_requirement_sheet_in_datasheet_units():
    sheet = pd.read_csv(ROOT / "reports" / "procurement_spinner" / "requirements_sheet.csv")
    assert list(sheet.key) == ["bias_m_s2", "scale_factor", "cross_axis",
                               "noise_density_m_s2_per_rthz", "misalignment_tol_rad",
                               "position_tol_m"]
    units = " ".join(sheet.requirement)
    for unit in ("µg", "ppm", "µg/√Hz", "arcsec", "µm"):
        assert unit in units
    assert sheet.share_of_budget.sum() == pytest.approx(1.0, rel=1e-9)  # the budget binds
    assert (sheet.margin_to_best >= 1.0 - 1e-12).all()
    html = (ROOT / "reports" / "procurement_spinner" / "report.html").read_text("utf-8")
    assert "Requirement sheet: requirements" in html and "margin to best achievable" in html


@pytest.mark.parametrize("failure", [RuntimeError("boom"), KeyboardInterrupt()])
@pytest.mark.slow
def test_failed_run_leaves_previous_report_untouched(tmp_path, monkeypatch, failure):
    study = load_study(ROOT / "studies" / "fig5_budget.toml")
    out = report_folder.write_report(study, run_study(study), tmp_path / "fig5_budget")
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def explode(*args, **kwargs):
        raise failure
    monkeypatch.setattr(report_folder, "render_html", explode)
    with pytest.raises(type(failure)):
        report_folder.write_report(study, run_study(study), out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["fig5_budget"]  # no temporary left


@pytest.mark.parametrize("body, message", [
    ('[study]\ntitle = "x"\n[[tables]]\nname = "t"\nkind = "budget"\nlever_arm = "0.1 mg"\n'
     'omega_min = "1 rad/s"\nrate_error = "0.01 rad/s"\n',
     ":6: tables[0].lever_arm: expected a length"),
    ('[study]\ntitle = "x"\n[[tables]]\nname = "t"\nkind = "budget"\nlever_arm = "0.1 m"\n'
     'omega_min = "1 rad/s"\nrate_eror = "0.01 rad/s"\n',
     ":8: tables[0].rate_eror: expected a key of a 'budget' table"),
    ('[study]\ntitle = "x"\n[[tables]]\nname = "t"\nkind = "budget"\nlever_arm = "0.1 m"\n'
     'omega_min = "1 rad/s"\n', ": tables[0].rate_error: expected a value (required"),
    ('[study]\ntitle = "x"\n[[tables]]\nname = "a"\nkind = "installation"\n'
     'specific_force = "1 g"\nomega_max = "1 rad/s"\nlever_arm = "1 m"\n[[tables]]\n'
     'name = "b"\nkind = "allocation"\n[tables.design]\nlever_arm = "-5 mm"\n',
     ":13: tables[1].design.lever_arm: expected a positive finite value"),
    ('[study]\ntitle = "x"\n[[tables]]\nname = "b"\nkind = "allocation"\n'
     '[tables.tolerances.bias]\nfixed = "1 m"\n',
     ":7: tables[0].tolerances.bias.fixed: expected an acceleration"),
    ('[study]\ntitle = "x"\n[[tables]]\nname = "t"\nkind = "wobble"\n',
     ":5: tables[0].kind: expected one of omega_minmin"),
    ('[study]\nnotes = "no title"\n', ": study.title: expected a [study] section with a title"),
    ('[study]\ntitle = "x"\n[[tables]]\nname = "t"\nkind = "budget"\nlever_arm = 0.1 m\n',
     ": expected valid TOML ("),
])
def test_bad_study_files(tmp_path, capsys, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body, encoding="utf-8")
    status = main(["run", str(path), "--out", str(tmp_path / "out")])
    out, err = capsys.readouterr()
    assert status == 2 and out == "" and err.count("\n") == 1
    assert err.startswith(f"gfimu-design: error: {path}") and message in err
    assert not (tmp_path / "out").exists()  # nothing written


def test_load_study_raises_input_error():
    with pytest.raises(InputError):
        load_study(ROOT / "studies" / "does_not_exist.toml")


def test_run_is_quiet_when_not_on_a_terminal(tmp_path, capsys):
    status = main(["run", str(ROOT / "studies" / "worked_example_10.toml"), "--out",
                   str(tmp_path / "w")])
    out, err = capsys.readouterr()
    assert status == 0 and err == "" and "worked_example_10" in out


HEAVY = """[study]
title = "two seconds of verification"
[[tables]]
name = "a"
kind = "verification"
units = 1000
states = 500
adversarial = 0
bounds = ["paper"]
"""


@pytest.mark.parametrize("quiet", [False, True])
@pytest.mark.slow
def test_progress_on_a_terminal_for_long_runs(tmp_path, quiet):
    """A run of more than a second shows progress on a terminal's stderr; --quiet shows none."""
    import sys

    study = tmp_path / "heavy.toml"
    study.write_text(HEAVY, encoding="utf-8")
    command = [sys.executable, "-m", "gfimu_design", "run", str(study), "--out",
               str(tmp_path / "out"), "--workers", "1"] + (["--quiet"] if quiet else [])
    status, shown = on_a_terminal(command)
    assert status == 0
    if quiet:
        assert shown == ""
    else:
        assert "heavy:" in shown and "table" in shown  # tqdm's bar: "heavy: 100%|…| 1/2 …"


def test_a_studys_requirement_is_the_commands_record(tmp_path, capsys):
    """One assembly of a point's requirement: a study's one-point allocation table holds
    the record `gfimu-design requirements` prints for the same point, key for key."""
    study_file = tmp_path / "one.toml"
    study_file.write_text('[study]\ntitle = "one"\n[[tables]]\nname = "r"\nkind = "allocation"\n'
                          '[tables.design]\nlever_arm = "25 mm"\nomega_min = "10 rev/s"\n'
                          'omega_max = "50 rev/s"\nspecific_force = "20 g"\n'
                          'rate_error = "2 deg/s"\nbound = "tight"\n', "utf-8")
    row = run_table(load_study(study_file).tables[0]).iloc[0]
    status = main(["requirements", "--lever-arm", "25 mm", "--omega-min", "10 rev/s",
                   "--omega-max", "50 rev/s", "--specific-force", "20 g", "--rate-error",
                   "2 deg/s", "--bound", "tight", "--no-joint-sheet", "--format", "json"])
    record = json.loads(capsys.readouterr().out)
    assert status == 3 and row.status == record["status"] == "infeasible"
    shared = [key for key in record if key in row.index and key != "remedies"]
    assert len(shared) > 40
    for key in shared:
        if record[key] is None:  # JSON's null for a value a failed point has not
            assert pd.isna(row[key]), key
        elif isinstance(record[key], float):
            assert row[key] == pytest.approx(record[key], rel=1e-12, nan_ok=True), key
        else:
            assert str(row[key]) == str(record[key]), key
    assert "lever arm" in row.remedies and len(record["remedies"]) >= 3


def test_a_studys_array_file_is_read_beside_the_study_and_recorded(tmp_path, monkeypatch):
    """`[tables.design] array = "array.toml"` is the file beside the study (as a --config
    file's is), wherever the command runs; the manifest names it by absolute path and
    content hash. Here another folder holds a different array.toml: it is not read."""
    import hashlib
    import shutil

    study_dir, elsewhere = tmp_path / "study", tmp_path / "elsewhere"
    study_dir.mkdir()
    elsewhere.mkdir()
    shutil.copy(ROOT / "examples" / "array.toml", study_dir / "array.toml")
    (elsewhere / "array.toml").write_text("not an array file", "utf-8")
    (study_dir / "s.toml").write_text(
        '[study]\ntitle = "beside"\n[[tables]]\nname = "r"\nkind = "allocation"\n'
        '[tables.design]\narray = "array.toml"\nbound = "tight"\n', "utf-8")
    monkeypatch.chdir(elsewhere)
    study = load_study(study_dir / "s.toml")
    expected = (study_dir / "array.toml").resolve()
    assert study.inputs == ({"table": "r", "path": str(expected), "sha256": hashlib.sha256(
        expected.read_bytes()).hexdigest()},)
    out = report_folder.write_report(study, run_study(study), tmp_path / "out")
    manifest = json.loads((out / "manifest.json").read_text("utf-8"))
    assert manifest["study"]["inputs"][0]["path"] == str(expected)
    assert manifest["study"]["inputs"][0]["sha256"] == study.inputs[0]["sha256"]


@pytest.mark.parametrize("study", STUDIES, ids=lambda path: path.stem)
def test_no_committed_plot_prints_raw_mathtext(study):
    """Log axes are labelled in plain numbers: the reports do not parse mathtext (a user's
    '$' is drawn as typed), so matplotlib's '$\\mathdefault{10^{3}}$' labels would show as
    such (they did, in three committed reports, before plots._plain_log_ticks)."""
    page = (ROOT / "reports" / load_study(study).name / "report.html").read_text("utf-8")
    assert "mathdefault" not in page
