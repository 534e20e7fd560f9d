"""The house: layers as subpackages, each importing only the ones below it; no import
circles (function-level imports included); module names a reader can tell apart; a thin CLI;
a light public API; tests that mirror the layers (docs/architecture.md)."""

import argparse
import ast
import importlib
import itertools
import subprocess
import sys
from importlib.util import resolve_name
from pathlib import Path

import pytest

import gfimu_design

PACKAGE = Path(gfimu_design.__file__).parent
TESTS = Path(__file__).parent
LAYERS = ("errors", "version", "physics", "derivation", "simulation", "execution", "buying",
          "io", "reporting", "cli")
"""Bottom to top: a module may import from its own layer and the ones before it."""
BASE = {"errors": 0, "version": 0}  # the foundation: both at the bottom
HEAVY = ("pandas", "cvxpy", "matplotlib", "scipy", "dask", "multiprocessing")
CLI_FUNCTION_LINES = 40  # "no command longer than a screen"


def modules() -> dict[str, Path]:
    """Every module of the package by dotted name (packages by their own name)."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = ("gfimu_design", *path.relative_to(PACKAGE).with_suffix("").parts)
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


MODULES = modules()


def imports(name: str) -> set[str]:
    """Every module of the package that ``name`` imports, at any depth of its code."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = resolve_name("." * node.level + (node.module or ""), package) \
                if node.level else node.module
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base
                       for alias in node.names]
        else:
            continue
        found |= {target for target in targets if target in MODULES}
    return found - {name}


def layer(name: str) -> int | None:
    """The place of a module's layer in LAYERS (None for the package root and __main__)."""
    parts = name.split(".")
    if len(parts) == 1 or parts[1] == "__main__":
        return None
    return BASE.get(parts[1], LAYERS.index(parts[1]))


@pytest.mark.parametrize("name", [n for n in MODULES if layer(n) is not None])
def test_each_module_imports_only_its_layer_and_those_below(name):
    above = {target for target in imports(name)
             if layer(target) is None or layer(target) > layer(name)}
    assert not above, f"{name} imports from a layer above it: {sorted(above)}"


def test_no_import_circles():
    graph = {name: imports(name) for name in MODULES}
    state: dict[str, int] = {}  # 1 on the current path, 2 done

    def visit(name, path):
        state[name] = 1
        for target in sorted(graph[name]):
            if state.get(target) == 1:
                pytest.fail("import circle: " + " -> ".join([*path, name, target]))
            if target not in state:
                visit(target, [*path, name])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [])


def test_the_physics_reads_no_files_and_uses_no_pandas_or_solvers():
    for name, path in MODULES.items():
        if name.startswith("gfimu_design.physics"):
            tree = ast.parse(path.read_text("utf-8"))
            external = {alias.name.split(".")[0] for node in ast.walk(tree)
                        if isinstance(node, ast.Import) for alias in node.names}
            external |= {node.module.split(".")[0] for node in ast.walk(tree)
                         if isinstance(node, ast.ImportFrom) and node.level == 0}
            assert external <= {"numpy", "math", "dataclasses", "functools", "itertools",
                                "contextlib", "contextvars", "__future__"}, (
                name, external)
            assert "open(" not in path.read_text("utf-8"), name


def _distance(a: str, b: str) -> int:
    """Levenshtein distance of two short names."""
    row = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        previous, row[0] = row[0], i
        for j, y in enumerate(b, 1):
            previous, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, previous + (x != y))
    return row[-1]


def test_module_names_can_be_told_apart():
    names = {name: name.rpartition(".")[2] for name in MODULES if "." in name}
    for (a, short_a), (b, short_b) in itertools.combinations(names.items(), 2):
        assert _distance(short_a, short_b) > 1, f"{a} and {b} differ by at most one letter"


@pytest.mark.parametrize("name", list(MODULES))
def test_every_module_says_what_it_holds(name):
    docstring = ast.get_docstring(ast.parse(MODULES[name].read_text("utf-8")))
    assert docstring and len(docstring.splitlines()[0]) > 20, name


def test_cli_functions_fit_on_a_screen():
    for name, path in MODULES.items():
        if name.startswith("gfimu_design.cli"):
            for node in ast.walk(ast.parse(path.read_text("utf-8"))):
                if isinstance(node, ast.FunctionDef):
                    lines = node.end_lineno - node.lineno + 1
                    assert lines <= CLI_FUNCTION_LINES, f"{name}.{node.name}: {lines} lines"


def test_public_api_resolves_every_name():
    for name in gfimu_design.__all__:
        assert getattr(gfimu_design, name) is not None, name
    with pytest.raises(AttributeError):
        gfimu_design.no_such_function  # noqa: B018


def _heavy_after(code: str) -> list[str]:
    check = (f"import sys; {code}; "
             f"sys.stderr.write(' '.join(m for m in {HEAVY!r} if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True,
                            check=True)
    return result.stderr.split()


@pytest.mark.parametrize("code", [
    "import gfimu_design",
    "import gfimu_design.cli as c; c.build_parser()",
    "from gfimu_design.cli import main; main(['region', '--lever-arm', '0.1 m', "
    "'--accel-error', '1e-3'])",
])
def test_start_up_imports_no_heavy_module(code):
    """``import gfimu_design``, building the parser (every ``--help``) and ``region`` load
    none of pandas, cvxpy, matplotlib, scipy, dask, multiprocessing."""
    assert _heavy_after(code) == []


START_UP_FREE = ("gfimu_design.derivation.design_points", "gfimu_design.io.design_input",
                 "gfimu_design.physics.observability", "gfimu_design.physics.installation",
                 "gfimu_design.simulation.imperfect_units", "gfimu_design.io.array_files")
"""The package's own heavier modules, which ``--help`` and ``region`` need not load (issue 13,
goal 1: the option names live in light modules; each command imports the rest itself)."""


@pytest.mark.parametrize("argv", [["--help"], ["region", "--lever-arm", "0.1 m",
                                               "--accel-error", "1e-3"]])
def test_start_up_loads_only_what_it_parses(argv):
    """``--help`` and ``region`` load none of START_UP_FREE, and build only the subcommand
    run (the full parser, for tests and tools, still builds every one)."""
    code = (f"import sys; from gfimu_design.cli import main; main({argv!r}); "
            f"sys.stderr.write(' '.join(m for m in {START_UP_FREE!r} if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0 and result.stderr.split() == []
    import gfimu_design.cli as cli

    sub = next(a for a in cli.build_parser("region")._actions
               if isinstance(a, argparse._SubParsersAction))
    assert list(sub.choices) == ["region"]
    full = next(a for a in cli.build_parser()._actions
                if isinstance(a, argparse._SubParsersAction))
    assert list(full.choices) == [command.name for command in cli.COMMANDS]


def test_tests_mirror_the_layers():
    folders = {path.name for path in TESTS.iterdir()
               if path.is_dir() and any(path.glob("test_*.py"))}
    layers = {path.name for path in PACKAGE.iterdir() if (path / "__init__.py").exists()}
    assert folders == layers
    for package in layers:
        importlib.import_module(f"gfimu_design.{package}")
