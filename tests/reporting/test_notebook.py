"""The notebook API: every public function names its parameters (what tab completion and an
IDE show), the classes it takes are exported and seen by a type checker, and a value of the
wrong type or unit raises the package's own InputError naming the parameter."""

import ast
import inspect
from pathlib import Path

import pandas as pd
import pytest

import gfimu_design as g
from gfimu_design.io.units import ACCELERATION
from gfimu_design.reporting import notebook

INIT = Path(g.__file__)
DESIGN_FUNCTIONS = (g.requirements, g.parts, g.sweep, g.verify)


@pytest.mark.parametrize("function", DESIGN_FUNCTIONS, ids=lambda f: f.__name__)
def test_every_design_field_is_a_named_parameter(function):
    parameters = inspect.signature(function).parameters
    kinds = {p.kind for p in parameters.values()}
    assert inspect.Parameter.VAR_KEYWORD not in kinds
    assert inspect.Parameter.VAR_POSITIONAL not in kinds
    assert set(notebook.DESIGN_FIELDS) <= set(parameters)
    assert all(p.annotation is not inspect.Parameter.empty for p in parameters.values())


def test_the_public_names_are_the_ones_a_type_checker_sees():
    """Every name of ``_API`` (loaded on first use) is also imported under TYPE_CHECKING, as
    itself, so an IDE completes it and knows its type; and each resolves at run time."""
    tree = ast.parse(INIT.read_text("utf-8"))
    guarded = next(node for node in tree.body if isinstance(node, ast.If)
                   and getattr(node.test, "id", "") == "TYPE_CHECKING")
    seen = {alias.asname or alias.name for node in guarded.body
            for alias in node.names}
    assert seen == set(g._API)
    for name in g._API:
        assert getattr(g, name) is not None
    for cls in ("Designs", "DesignGrid", "Tolerance", "LeverArmDesign", "LocalExecutor",
                "DaskExecutor", "Executor"):
        assert isinstance(getattr(g, cls), type)
    assert (INIT.parent / "py.typed").exists()


WRONG = [
    (g.requirements, {"tolerances": 5}, "tolerances"),
    (g.requirements, {"tolerances": {"bias": 5}}, "tolerances.bias"),
    (g.requirements, {"tolerances": {"wobble": {"fixed": "1 ug"}}}, "tolerances.wobble"),
    (g.requirements, {"lever_arm": [0.1]}, "lever_arm"),
    (g.requirements, {"lever_arm": True}, "lever_arm"),
    (g.requirements, {"lever_arm": "5 rev/s"}, "lever_arm"),
    (g.requirements, {"omega_min": "2 Hz"}, "omega_min"),
    (g.requirements, {"bound": 3}, "bound"),
    (g.requirements, {"bound": "best"}, "bound"),
    (g.parts, {"catalogues": 5}, "catalogues"),
    (g.parts, {"catalogues": [5]}, "catalogues"),
    (g.parts, {"catalogues": "no-such-catalogue.toml"}, "no-such-catalogue.toml"),
    (g.sweep, {"points": 5}, "points"),
    (g.sweep, {"executor": "local"}, "executor"),
    (g.sweep, {"lever_arm": {"start": 1}}, "lever_arm"),
    (g.verify, {"points": "six"}, "points"),
    (g.verify, {"executor": 2}, "executor"),
    (g.verify, {"units": -1}, "units"),
    (g.verify, {"bounds": 5}, "bounds"),
    (g.verify, {"bounds": [5]}, "bounds"),
    (g.parts, {"builtin_catalogue": "no"}, "builtin_catalogue"),
    (g.requirements, {"joint_sheet": "no"}, "joint_sheet"),
    (g.allocate, {"designs": 5}, "designs"),
    (g.design_points, {"values": 5}, "values"),
]


@pytest.mark.parametrize("function, kwargs, named", WRONG,
                         ids=[f"{f.__name__}-{next(iter(k))}-{i}" for i, (f, k, _) in
                              enumerate(WRONG)])
def test_a_wrong_type_or_unit_is_an_input_error_naming_the_parameter(function, kwargs, named):
    with pytest.raises(g.InputError, match=named.replace(".", r"\.")):
        function(**kwargs)


def test_one_catalogue_path_is_one_file_not_its_characters(tmp_path):
    """``catalogues="mine.toml"`` reads that file (it used to iterate the string)."""
    mine = tmp_path / "mine.toml"
    mine.write_text('[[part]]\nname = "Mine"\naxes = 1\nranges = ["50 g"]\nsource = "bench"\n'
                    'noise_density = { value = "5 ug/rtHz", spec = "typ" }\n', "utf-8")
    table = g.parts(lever_arm="150 mm", specific_force="5 g", bound="tight",
                    catalogues=str(mine), builtin_catalogue=False)
    assert list(table.part) == ["Mine"]


def test_tolerance_objects_and_typed_tables_mix():
    fixed = g.requirements(bound="tight", joint_sheet=False, tolerances={
        "noise_density": {"fixed": "10 ug/rtHz"},
        "position": g.Tolerance(1e-7, 1e-3, 1e-5, fixed=2e-6)})
    assert fixed.noise_density_m_s2_per_rthz[0] == pytest.approx(10e-6 * 9.80665, rel=1e-12)
    assert fixed.position_tol_m[0] == 2e-6


def test_points_and_design_fields_are_not_both_given():
    with pytest.raises(g.InputError, match="lever_arm"):
        g.sweep(g.design_points({}), lever_arm="5 mm")


@pytest.mark.parametrize("tables", [{"x": 5}, [("a", 1)], {"x": ("allocation", 5)}])
def test_render_html_says_what_it_takes(tables):
    """Issue 37: ``g.render_html("t", {"x": 5})`` raised a TypeError from inside; it is an
    InputError naming ``tables`` and what it expects."""
    import gfimu_design as g
    from gfimu_design.errors import InputError

    with pytest.raises(InputError) as caught:
        g.render_html("t", tables)
    assert caught.value.field == "tables" and "DataFrame" in str(caught.value)


@pytest.mark.slow  # whole searches (5-8 s): the full suite's
def test_choose_in_a_notebook_carries_the_chosen_designs_record(tmp_path):
    """``g.choose`` gives the commands' record: ``attrs["design"]`` is the first row's design
    (part, layout, lever arm, route, certified bound), its sheet with pass/fail, and
    ``attrs["buy"]`` its sentence."""
    from tests.catalogue_files import good_catalogue

    table = g.choose(omega_min="2 rev/s", rate_error="10 deg/s", specific_force="2 g",
                     housing="100 mm cube", layouts=["six"], builtin_catalogue=False,
                     catalogues=good_catalogue(tmp_path))
    design, first = table.attrs["design"], table.iloc[0]
    assert all(design[key] == first[key] for key in ("part", "layout", "lever_arm_m",
                                                     "calibration_route",
                                                     "certified_upper_rad_s"))
    assert table.attrs["buy"].startswith(f"buy {first.packages} × {first.part} (")
    assert all(line["passes"] is not False for line in design["requirement"]["sheet"])
    shown = table._repr_html_()  # issue 39 item 3: led by the buy, then the sheet
    assert shown.startswith(f"<p><b>Buy {first.packages} × {first.part} (")
    assert shown.index("pass/fail") < shown.index(f"{len(table)} designs ranked")
    assert isinstance(table.head(2), pd.DataFrame) and len(table.head(2)) == 2


def test_a_requirement_shows_as_its_sheet_and_stays_a_dataframe():
    """Issue 39 item 3: a notebook shows the requirement's sheet — each line in its
    datasheet unit with its share of the worst error, the shares adding to 100 % — not
    "[1 rows x 55 columns]"; every column is still there."""
    import re

    from gfimu_design.io.units import datasheet

    sheet = g.requirements(lever_arm="40 mm", joint_sheet=False)
    shown = sheet._repr_html_()
    record = sheet.iloc[0]
    assert len(sheet.columns) > 50 and record.status == "optimal"
    assert f"<td>{datasheet(record.bias_m_s2, ACCELERATION, 4)}</td>" in shown
    shares = [float(x) for x in re.findall(r"<td>([\d.]+) %</td>", shown)]
    assert len(shares) == 6 and sum(shares) == pytest.approx(100.0, abs=0.3)  # 0.1 % each
    assert type(sheet[["status"]]) is pd.DataFrame  # a slice is a plain frame


def test_the_tradeoff_plot_draws_a_sweeps_front_and_budget_split():
    table = g.sweep(lever_arm="5 mm:300 mm:10:log", bound="tight")
    plot = g.tradeoff_plot(table)
    assert len(plot.svgs) == 2 and all(svg.startswith("<svg") for svg in plot.svgs)
    assert plot._repr_html_().count("<figure><svg") == 2
