"""The bad-input corpus: every command and every file kind, each case answered with exit 2,
one line on stderr that names the source the user typed (option, or file, line and key),
no traceback, nothing on stdout, and nothing written or removed.

The cases are tables: quantities with bad values for every field of every command, sweep
axes, options, and malformed config, array (TOML, CSV), study and sheet files, bench logs,
catalogue and route entries (issue 37). The classes of bad file every slot meets alike
(missing, a folder, a pipe, binary, …) are in test_file_classes.
"""

import os
from pathlib import Path

import pytest

from gfimu_design.cli import main

EXAMPLE_UNIT = Path(__file__).resolve().parents[2] / "examples" / "mimu4444.toml"

COMMAND_FIELDS = {
    # command -> (required options, the quantity fields it takes)
    "region": (["--lever-arm", "0.1 m", "--accel-error", "1e-3"],
               ["lever_arm", "accel_error", "relative_error"]),
    "budget": (["--omega-min", "5 rev/s", "--rate-error", "0.5 deg/s", "--lever-arm", "10 mm"],
               ["omega_min", "rate_error", "lever_arm"]),
    "installation": (["--specific-force", "9.81", "--omega-max", "32", "--lever-arm", "0.01"],
                     ["specific_force", "omega_max", "angular_accel", "lever_arm"]),
    "example": ([], ["lever_arm", "omega_min", "rate_error", "specific_force", "omega_max",
                     "angular_accel", "relative_error"]),
    "requirements": ([], ["lever_arm", "omega_min", "rate_error", "specific_force", "omega_max",
                          "angular_accel", "noise_bandwidth", "noise_sigmas"]),
    "sweep": ([], ["lever_arm", "omega_min", "rate_error", "specific_force", "omega_max",
                   "angular_accel", "noise_bandwidth", "noise_sigmas"]),
    "verify": (["--units", "2", "--states", "2", "--adversarial", "0"],
               ["lever_arm", "omega_min", "rate_error", "specific_force", "omega_max",
                "angular_accel", "noise_bandwidth", "noise_sigmas"]),
    "array": ([], ["lever_arm", "specific_force", "omega_max", "angular_accel"]),
}
NON_NEGATIVE = {"specific_force", "angular_accel"}
WRONG_KIND = {  # a unit of another dimension for each field
    "lever_arm": "1 s", "accel_error": "1 m", "relative_error": "1 m", "omega_min": "1 m/s",
    "rate_error": "1 rad", "specific_force": "1 rad/s", "omega_max": "5 Hz",
    "angular_accel": "1 m/s^2", "noise_bandwidth": "1 m", "noise_sigmas": "1 s",
}
BAD_VALUES = ["-1", "nan", "inf", "1e999", "1e308", "abc", "", "1 furlong", "1..2", "1 m m",
              "٣"]  # 1e308: finite, but past every field's ceiling (io.fields.Field.most)


def _quantity_cases():
    for command, (required, fields) in COMMAND_FIELDS.items():
        for field in fields:
            option = "--" + field.replace("_", "-")
            values = BAD_VALUES + [WRONG_KIND[field]] + ([] if field in NON_NEGATIVE else ["0"])
            for value in values:
                argv = [command, *_without(required, option), f"{option}={value}"]
                yield pytest.param(argv, {}, option, id=f"{command}{option}={value!r}")


def _without(argv, option):
    """``argv`` without ``option`` and its value."""
    out, skip = [], False
    for item in argv:
        if skip:
            skip = False
        elif item == option:
            skip = True
        else:
            out.append(item)
    return out


AXIS_CASES = [
    ("--lever-arm", "5 mm:1 mm:3"), ("--lever-arm", "5 mm:10 mm:1"),
    ("--lever-arm", "5 mm:10 mm:x"), ("--lever-arm", "5 mm:10 mm:٣"),
    ("--lever-arm", "5 mm:10 mm:99999999999"), ("--lever-arm", "5 mm:10 mm:3:cubic"),
    ("--lever-arm", "5 mm:10 mm"), ("--omega-min", "1 rev/s:2 rev/s:3:log:x"),
    ("--omega-min", "1 rev/s:20 rev/s:3"), ("--rate-error", "0.1 deg/s:5 rev/s:3"),
    ("--lever-arm", "1 mm:1 m:100000"), ("--omega-max", "1 m:2 m:3"),
]
OPTION_CASES = [
    (["sweep", "--workers=0"], "--workers"), (["sweep", "--workers=-1"], "--workers"),
    (["budget", "--omega-min", "1 rad/s", "--rate-error", "2 rad/s", "--lever-arm", "0.1"],
     "--rate-error: expected a value < omega_min"),
    (["example", "--rate-error", "100 rad/s"], "--rate-error: expected a value < omega_min"),
    # options that would do nothing are refused, not ignored
    (["verify", "--witness", "w.json", "--units", "5"], "--units: expected no --units with"),
    (["verify", "--witness", "w.json", "--lever-arm", "5 mm"], "--lever-arm: expected no"),
    (["sweep", "--bound", "joint", "--method", "cvxpy"], "--method: expected no --method"),
    (["parts", "--no-builtin-catalogue"], "--no-builtin-catalogue: expected a --catalogue"),
    (["sweep", "--workers=1000"], "--workers"),
    (["sweep", "--executor", "dask", "--workers=-1"], "--workers"),
    (["sweep", "--executor", "local", "--scheduler", "tcp://h:1"], "--scheduler"),
    (["sweep", "--executor", "dask", "--scheduler", "nonsense"], "--scheduler"),
    (["sweep", "--lever-arm-range", "5 mm:200 mm", "--workers", "2"], "--workers"),
    (["sweep", "--lever-arm-range", "5 mm:200 mm", "--method", "cvxpy"], "--method"),
    (["sweep", "--out", ""], "--out"), (["sweep", "--out", "."], "--out"),
    (["sweep", "--out", "folder"], "--out"), (["sweep", "--out", "user.csv"], "--out"),
    (["sweep", "--out", "link.csv"], "--out"),
    (["verify", "--seed=-1"], "--seed"), (["verify", "--units", "0"], "--units"),
    (["verify", "--states", "0"], "--states"), (["verify", "--adversarial=-1"], "--adversarial"),
    (["verify", "--units", "1000000", "--states", "10000"], "--units"),
    (["verify", "--bounds", "paper,wobbly"], "--bounds"),
    (["verify", "--bound", "tight"], "--bound"),
    (["verify", "--method", "cvxpy"], "--method"),
    (["verify", "--lever-arm-range", "5 mm:200 mm"], "--lever-arm-range"),
    (["requirements", "--format", "xml"], "--format"),
    (["requirements", "--layout", "cube"], "--layout"),
    (["requirements", "--layout", "hexagon"], "--layout"),
    (["requirements", "--fix", "bias"], "--fix"), (["requirements", "--fix", "wobble=1"], "--fix"),
    (["requirements", "--fix", "bias=1 m"], "--fix"),
    (["requirements", "--fix", "bias=1 g"], "--fix"),
    (["requirements", "--limit", "bias=1 m"], "--limit"),
    (["requirements", "--limit", "bias=1 mg:0.1 mg"], "--limit"),
    (["requirements", "--cost", "bias=abc"], "--cost"),
    (["requirements", "--cost", "position=1:100"], "--cost"),
    (["requirements", "--cost", "position=1e300"], "--cost"),
    (["requirements", "--lever-arm-range", "1 mm"], "--lever-arm-range"),
    (["requirements", "--lever-arm-range", "9 mm:1 mm"], "--lever-arm-range"),
    (["requirements", "--lever-arm-range", "1 mm:9 mm", "--size-cost", "x"], "--size-cost"),
    (["requirements", "--lever-arm-range", "1 mm:9 mm", "--method", "cvxpy"], "--method"),
    (["requirements", "--method", "cvxpy_rebuild"], "--method"),  # the benchmark's path
    (["requirements", "--omega-min", "1 rev/s", "--rate-error", "2 rev/s"], "--rate-error"),
    (["requirements", "--omega-min", "10 rev/s"], "--omega-min"),
    (["requirements", "--omega-max", "1 rev/s"], "--omega-max"),
    (["requirements", "--convention", "paper", "--layout", "nine"], "--convention"),
    (["requirements", "--config"], "--config"), (["requirements", "--wobble"], "--wobble"),
    (["requirements", "--array", "missing.toml"], "missing.toml"),
    (["requirements", "--array", "folder"], "folder"),
    (["region", "--lever-arm", "0.1 m", "--accel-error", "1e-3", "--curve", "1:2"], "--curve"),
    (["region", "--lever-arm", "0.1 m", "--accel-error", "1e-3", "--curve", "x"], "--curve"),
    (["region", "--lever-arm", "0.1 m"], "--accel-error"),
    (["array", "--layout", "six", "--bound", "search"], "--bound"),
    (["array", "--array", "missing.csv"], "missing.csv"),
    (["run", "missing.toml"], "missing.toml"), (["run"], "STUDY.toml"),
    (["run", "ok.toml", "--out", ""], "--out"), (["run", "ok.toml", "--out", "."], "--out"),
    (["run", "ok.toml", "--out", "user.csv"], "--out"),
    (["run", "ok.toml", "--out", "link.csv"], "--out"),
    (["run", "ok.toml", "--out", "folder"], "--out"),
    (["run", "ok.toml", "--workers", "0"], "--workers"),
    (["run", "ok.toml", "--scheduler", "tcp://h:1"], "--scheduler"),
    (["wobble"], "wobble"),
]

CONFIG_FILES = [  # requirements --config FILE
    ("[design\n", "expected valid TOML"), (b"[design]\nlever_arm = \"\xff\"\n", "UTF-8"),
    ("[wobble]\n", "[wobble]"), ("name = 'x'\n", "[name]"), ("design = 5\n", "design"),
    ("[[design]]\nlever_arm = '1 m'\n", "design"),
    ("[design]\nwobble = 1\n", "design.wobble"),
    ("[design]\nlever_arm = '1 s'\n", ":2: design.lever_arm"),
    ("[design]\nlever_arm = ['1 m']\n", "design.lever_arm"),
    ("[design]\nlayout = ['six']\n", "design.layout"), ("[design]\narray = 5\n", "design.array"),
    ("[design]\nlayout = 'six'\narray = 'a.toml'\n", "design.array"),
    ("[design]\nconvention = 'wobbly'\n", "design.convention"),
    ("[design]\nbound = 3\n", "design.bound"),
    ("[design]\nnoise_sigmas = -3\n", "design.noise_sigmas"),
    ("[tolerances]\nbias = 5\n", "tolerances.bias"),
    ("[tolerances.wobble]\nlower = 1\n", "tolerances"),
    ("[tolerances.bias]\nwobble = 1\n", "bias.wobble"),
    ("[tolerances.bias]\nlower = '1 m'\n", "bias.lower"),
    ("[tolerances.bias]\nfixed = '1 g'\n", "bias.fixed"),
    ("[tolerances.position]\nexponent = 100\n", "position.exponent"),
    ("[lever_arm_range]\nlower = '1 mm'\n", "lever_arm_range.upper"),
    ("[lever_arm_range]\nlower = '1 mm'\nupper = '1 s'\n", "lever_arm_range.upper"),
    ("x = " + "[" * 5000 + "]" * 5000 + "\n", "nested"),
    ("x = 1\n" * 2_000_000, "bytes"),
    ("", "c.toml: expected a config file that sets something"),  # a copy that failed
    ("# only a comment\n", "(this file sets nothing)"),
]
SIX_POSITIONS = ("[array]\npositions = [[0.1,0,0],[0,0.1,0],[0,0,0.1],[-0.1,0,0],[0,-0.1,0],"
                 "[0,0,-0.1]]\n")
ARRAY_FILES = [  # requirements --array FILE, name -> content
    ("a.toml", "x = 1\n", "[array] table"),
    ("a.toml", "[array]\npositions = 5\n", "array.positions"),
    ("a.toml", "[array]\npositions = [[0.1, 0, 0]]\naxes = [[1, 0, 0]]\n", "at least 6"),
    ("a.toml", "[array]\npositions = [[0.1, 0]]\naxes = [[1, 0]]\n", "array.positions"),
    ("a.toml", "[array]\npositions = [['1 mg', 0, 0]]\naxes = [[1, 0, 0]]\n", "array.positions"),
    ("a.toml", "[array]\npositions = [[0.1, 0, 0]]\n", "axes, or lambda and mu"),
    ("a.toml", "[array]\npositions = [[0.1,0,0],[0,0.1,0],[0,0,0.1],[-0.1,0,0],[0,-0.1,0],"
               "[0,0,-0.1]]\naxes = [[2,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]]\n",
     "unit vectors"),
    ("a.toml", "[array]\npositions = [[0.1,0,0]]\nlambda = 'x'\nmu = 'y'\n", "array.lambda"),
    ("a.toml", SIX_POSITIONS + "lambda = 5\nmu = [0,0,0,0,0,0]\n",
     "array.lambda: expected a list of 6 angles"),
    ("a.toml", SIX_POSITIONS + "lambda = [1,1,1,1,1,1]\nmu = [0,0,0]\n",
     "array.mu: expected a list of 6 angles"),
    ("a.toml", "[array]\npositions = [[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]\n"
               "axes = [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]]\n",
     "--array: expected"),  # no lever arm: observes no rate (no warnings on the way)
    ("a.toml", "[array\n", "valid TOML"), ("a.toml", b"\xff\xfe[array]\n", "UTF-8"),
    ("a.toml", SIX_POSITIONS + "axes = [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]]\n"
               "lamda = 1\n", ":4: array.lamda: expected a key among"),  # never ignored
    ("a.toml", "[array]\npositions = [['1e300 m',0,0],[0,0.1,0],[0,0,0.1],[-0.1,0,0],[0,-0.1,0],"
               "[0,0,-0.1]]\naxes = [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]]\n",
     "array.positions: expected coordinates within 1000 m"),
    ("a.csv", "", "a CSV header"), ("a.csv", "x_m,y_m,z_m,ex,ey,ez\n", "a CSV header"),
    ("a.csv", "x_m;y_m;z_m;ex;ey;ez\n0.1;0;0;1;0;0\n", "';'"),
    ("a.csv", b"x_m,y_m,z_m,ex,ey,ez\n0.1,0,0,1,0,\xff\n", "UTF-8"),
    ("a.csv", "x_m,y_m,z_m\n0.1,0,0\n", "columns x_m, y_m, z_m and"),
    ("a.csv", "x_m,y_m,z_m,ex,ey,ez\n0.1,0,0,one,0,0\n", "numbers in every column"),
    ("a.csv", "x_m,y_m,z_m,ex,ey,ez\n0.1,0,0,1,0\n", "numbers in every column"),
    ("a.csv", "x_m,y_m,z_m,ex,ey,ez\nnan,0,0,1,0,0\n", "finite"),
    ("a.csv", "x_m,y_m,z_m,ex,ey,ez\n" + "0.1,0,0,1,0,0\n" * 2000, "at most 1000"),
]
STUDY = ('[study]\ntitle = "t"\n[[tables]]\nname = "b"\nkind = "budget"\nomega_min = "1 rad/s"\n'
         'rate_error = "0.01 rad/s"\nlever_arm = "0.1 m"\n')
STUDY_FILES = [  # run FILE
    ('[study]\ntitle = "t"\nscheduler = "tcp://h:8786"\n[[tables]]\nname = "b"\n'
     'kind = "budget"\nomega_min = "1 rad/s"\nrate_error = "0.01 rad/s"\nlever_arm = "0.1 m"\n',
     ":3: study.scheduler: expected no scheduler with the local executor"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "l"\nkind = "layouts"\nlayouts = [["six"]]\n'
     'lever_arm = "0.1 m"\nspecific_force = "1 g"\nomega_max = "5 rev/s"\n'
     'accel_error = "1e-3"\nomega_min = "1 rev/s"\nrate_error = "1 deg/s"\n',
     ":6: tables[0].layouts"),
    ("[[tables]]\nname = 'b'\n", "study.title"), ("[study]\ntitle = 5\n", "study.title"),
    ("[[study]]\ntitle = 't'\n", "study.title"), ("[study]\ntitle = 't'\n", "tables"),
    ("[study]\ntitle = 't'\ntables = 5\n", "tables"),
    ("tables = [1, 2]\n[study]\ntitle = 't'\n", "tables[0]"),
    ("[study]\ntitle = 't'\n[wobble]\n", "[wobble]"),
    (STUDY.replace('title = "t"', 'title = "t"\nname = "../studies"'), ":3: study.name"),
    (STUDY.replace('title = "t"', 'title = "t"\nname = ""'), ":3: study.name"),
    (STUDY.replace('title = "t"', 'title = "t"\nname = "/tmp/x"'), ":3: study.name"),
    (STUDY.replace('title = "t"', 'title = "t"\nname = ["x"]'), ":3: study.name"),
    (STUDY.replace('title = "t"', 'title = "t"\nwobble = 1'), ":3: study.wobble"),
    (STUDY.replace('title = "t"', 'title = "t"\nworkers = 0'), ":3: study.workers"),
    (STUDY.replace('title = "t"', 'title = "t"\nworkers = 1000'), ":3: study.workers"),
    (STUDY.replace('title = "t"', 'title = "t"\nworkers = true'), ":3: study.workers"),
    (STUDY.replace('title = "t"', 'title = "t"\nexecutor = "gpu"'), ":3: study.executor"),
    (STUDY.replace('title = "t"', 'title = "t"\nscheduler = "nonsense"'), ":3: study.scheduler"),
    (STUDY.replace('title = "t"', 'title = "t"\nexecutor = "dask"\nscheduler = "tcp://h:8786"'),
     ":4: study.scheduler"),
    (STUDY.replace('name = "b"', 'name = ["b"]'), ":4: tables[0].name"),
    (STUDY.replace('name = "b"', 'name = "1b"'), ":4: tables[0].name"),
    (STUDY + STUDY.split("\n", 2)[2], "tables[1].name"),
    (STUDY.replace('kind = "budget"', 'kind = "wobble"'), ":5: tables[0].kind"),
    (STUDY.replace('kind = "budget"', 'kind = ["budget"]'), ":5: tables[0].kind"),
    (STUDY.replace('lever_arm = "0.1 m"', 'lever_arm = "0.1 mg"'), ":8: tables[0].lever_arm"),
    (STUDY.replace('lever_arm = "0.1 m"', ''), "tables[0].lever_arm"),
    (STUDY.replace('lever_arm = "0.1 m"', 'lever_arm = "0.1 m"\nwobble = 1'), "tables[0].wobble"),
    (STUDY.replace('omega_min = "1 rad/s"', 'omega_min = []'), "tables[0].omega_min"),
    (STUDY.replace('omega_min = "1 rad/s"', 'omega_min = [[1]]'), "tables[0].omega_min"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "v"\nkind = "verification"\nunits = -3\n',
     ":6: tables[0].units"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "v"\nkind = "verification"\nseed = -1\n',
     ":6: tables[0].seed"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "v"\nkind = "verification"\n[tables.design]\n'
     'lever_arm = "5 mm:9 mm:3"\n', "tables[0].design"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "a"\nkind = "allocation"\n[tables.design]\n'
     'omega_min = "10 rev/s"\n', ":7: tables[0].design.omega_min"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "a"\nkind = "allocation"\n[tables.tolerances]\n'
     'bias = 3\n', "tables[0].tolerances.bias"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "a"\nkind = "allocation"\nmethod = "fast"\n',
     ":6: tables[0].method"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "a"\nkind = "allocation"\n'
     'method = "cvxpy_rebuild"\n', ":6: tables[0].method"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "l"\nkind = "layouts"\nlayouts = ["hex"]\n'
     'lever_arm = "0.1 m"\nspecific_force = "1 g"\nomega_max = "5 rev/s"\n'
     'accel_error = "1 mg"\nomega_min = "2 rev/s"\nrate_error = "1 deg/s"\n',
     ":6: tables[0].layouts"),
    ('[study]\ntitle = "t"\n[[tables]]\nname = "i"\nkind = "installation"\nbounds = "paper"\n'
     'specific_force = "1 g"\nomega_max = "5 rev/s"\nlever_arm = "0.1 m"\n',
     ":6: tables[0].bounds"),
    ("x = " + "[" * 5000 + "]" * 5000 + "\n", "nested"), (b"[study]\ntitle = '\xff'\n", "UTF-8"),
    (STUDY.replace('title = "t"', 'title = "  "'), ":2: study.title: expected a title that is"),
]


def _log(header: str, rows: int = 100, constant: bool = False) -> str:
    """A bench log body: ``header``, then ``rows`` evenly spaced rows of varying numbers."""
    columns = header.count(",")
    return header + "\n" + "".join(
        f"{i / 100:.2f}" + "".join(f",{0.0 if constant else (i * 7919 % 97) / 1e3:.3f}"
                                   for _ in range(columns)) + "\n" for i in range(rows))


PART = ('[[part]]\nname = "p"\naxes = 3\nranges = ["16 g"]\nsource = "a test"\n')
BENCH_LOGS = [  # issue 37: bench logs answered like every other file
    ("t,x [g],x [mg]", "column 'x [mg]': expected one column per axis"),
    ("t,x [mg", "its brackets do not close"),
    ("t,y (g", "its brackets do not close"),
]
ISSUE_37_CASES = [  # (argv, files, source)
    (["characterize", "c.csv"], {"c.csv": _log("t,x", constant=True)},
     "column 'x': expected an axis whose readings vary"),
    (["characterize", "folder"], {}, "folder: expected a bench-log CSV file, not a folder"),
    (["characterize", "h.csv"], {"h.csv": "t,x\n"}, "at least 64 samples"),
    (["characterize", "b.csv", "--range", "2 g", "--name", "caf\udce9"],
     {"b.csv": _log("t,x")}, "--name: expected UTF-8 text"),
    (["characterize", "b.csv", "--name=caf\udce9"], {"b.csv": _log("t,x")}, "--name"),
    (["optimise-layout", "--seed=-1"], {}, "--seed"),
    (["optimise-layout", "--out", "a.csv"], {}, "--out: expected an array file name ending"),
    (["characterize", "b.csv", "--range", "2 g", "--name", "", "--out", "rep"],
     {"b.csv": _log("t,x")}, "--name: expected a part name of printable text"),
    (["characterize", "b.csv", "--range", "2 g", "--name", "a\x7fb", "--out", "rep"],
     {"b.csv": _log("t,x")}, "--name"),
    (["characterize", "n.csv"], {"n.csv": _log("t,x").partition("\n")[2]}, "a header row"),
    (["requirements", "--bound", "paper", "--out", "s.xlsx", "--report", "s.xlsx"], {},
     "--report: expected a folder other than --out's path"),
    (["optimise-layout", "--starts=-1"], {}, "--starts"),
    (["optimise-layout", "--evaluations", "0"], {}, "--evaluations"),
    (["optimise-layout", "--evaluations=-5"], {}, "--evaluations"),
    (["choose", "--method", "cvxpy"], {}, "--method: expected no --method with choose"),
    (["choose", "--combination", "rss"], {}, "--combination: expected no --combination"),
    (["choose", "--layouts="], {}, "--layouts"), (["choose", "--layouts", "six,six"], {},
                                                   "--layouts"),
    (["requirements", "--bound", "yield", "--method", "cvxpy"], {},
     "--method: expected no --method with --bound yield"),
    (["requirements", "--config", "c.toml"], {"c.toml": '[design]\narray = "a\\u0000b.toml"\n'},
     "NUL character"),
    # found across the commands: a reading no accelerometer gives, or a spread too thin
    # for an Allan deviation; a parser's message of two lines; bytes that are not UTF-8
    # named by the positional they were given for; a misspelt key of a unit file
    (["characterize", "b.csv"], {"b.csv": _log("t,x [g]").replace(",0.000\n", ",1e300\n", 1)},
     "b.csv: column 'x [g]': expected readings of at most 1e+06 m/s²"),
    (["characterize", "b.csv"], {"b.csv": "t,x\n" + "".join(f"{i / 100:.2f},{i % 2}e-300\n"
                                                            for i in range(100))},
     "column 'x': expected an axis whose readings vary"),
    (["characterize", "b.csv"], {"b.csv": bytes(range(256)) * 16},
     "b.csv: expected a CSV file (a header row, then numbers)"),
    (["characterize", "caf\udce9.csv"], {}, "LOG.csv: expected UTF-8 text"),
    (["calibrate", "--array", "u.toml", "log.csv"],
     {"u.toml": SIX_POSITIONS + "axes = [[1,0,0],[0,1,0],[0,0,1],[-1,0,0],[0,-1,0],[0,0,-1]]\n"
                                'columns = ["a", "b", "c", "d", "e", "f"]\n[array.gyroscopes]\n'
                                'columns = ["g1", "g2", "g3"]\naxes = [[1,0,0],[0,1,0],[0,0,1]]\n'
                                'rnage = "2000 deg/s"\n'},
     "u.toml: array.gyroscopes: expected a table of columns, axes and range"),
    (["parts", "--routes", "r.toml"],
     {"r.toml": '[practice]\nmisalignment = "1 arcsec"\nposition = "1 um"\nnote = "n"\n'
                '[[route]]\nname = "r"\nlimit = "l"\nsource = "s"\n'},
     "a file of your own may not set it"),
    *[(["parts", "--catalogue", "p.toml"], {"p.toml": PART + price}, source)
      for price, source in [('price = 30\ncurrency = "euro"\n', ":7: part[0].currency: expected "
                             "a currency beside the price, as its ISO 4217 code"),
                            ('price = 30\ncurrency = ""\n', "part[0].currency"),
                            ('price = 30\ncurrency = 978\n', "part[0].currency"),
                            ('price = 30\n', "part[0].currency"),
                            ('price = -30\ncurrency = "EUR"\n', "part[0].price"),
                            ('currency = "EUR"\n', "part[0].price"),
                            ('noise_density = { value = "1e300 ug/rtHz" }\n',
                             ":6: part[0].noise_density.value: expected at most"),
                            ('scale_factor_stability = { value = "200 %" }\n',
                             "part[0].scale_factor_stability.value: expected at most 100 %")]],
    (["parts", "--catalogue", "p.toml"], {"p.toml": PART.replace('"16 g"', '"1e300 g"')},
     ":4: part[0].ranges: expected at most"),
    (["parts", "--routes", "r.toml"],
     {"r.toml": '[[route]]\nname = "r"\nlimit = "l"\nsource = "s"\n'
                'misalignment = { value = "1e300 deg" }\n'},
     ":5: route[0].misalignment.value: expected at most 90°"),
]


SHEET = {"omega_min_rad_s": 12.566, "rate_error_rad_s": 0.01745, "specific_force_m_s2": 9.81,
         "omega_max_rad_s": 31.4, "angular_accel_rad_s2": 0.0, "noise_bandwidth_hz": 100.0,
         "noise_sigmas": 3.0, "sheet": [{"key": key, "value_si": value} for key, value in [
             ("bias_m_s2", 1e-3), ("scale_factor", 1e-4), ("cross_axis", 1e-3),
             ("noise_density_m_s2_per_rthz", 1e-4), ("misalignment_tol_rad", 1e-3),
             ("position_tol_m", 1e-4)]]}


def _sheet(**change) -> str:
    """SHEET as JSON with the top-level keys of ``change`` replaced (None: left out)."""
    import json

    edited = {**SHEET, **change}
    return json.dumps({key: value for key, value in edited.items() if value is not None})


SHEET_FILES = [  # plan --sheet FILE (accept reads it alike: io.sheet_records)
    (_sheet(omega_max_rad_s=1e308), "s.json: omega_max_rad_s: expected at most 1e+06 rad/s"),
    (_sheet(omega_min_rad_s=-3), "s.json: omega_min_rad_s: expected a positive finite value"),
    (_sheet(noise_sigmas=True), "a requirement record with its sheet and envelope"),
    (_sheet(rate_error_rad_s=None), "a requirement record with its sheet and envelope"),
    (_sheet(sheet=SHEET["sheet"][:4] + SHEET["sheet"][5:]), "(misalignment_tol_rad missing)"),
    (_sheet(sheet=[None, *SHEET["sheet"]]), "lines each have a key and a value_si"),
    (_sheet(sheet=[{"key": None, "value_si": 1}, *SHEET["sheet"]]), "lines each have a key"),
    (_sheet(sheet=[{"key": [], "value_si": 1}, *SHEET["sheet"]]), "lines each have a key"),
    (_sheet(sheet=[{**line, "value_si": -1.0} for line in SHEET["sheet"]]), "a finite number >="),
    (_sheet(sheet=SHEET["sheet"] + SHEET["sheet"][:1]), "a sheet with each line once"),
    ("[1, 2]", "a requirement record"), ("{", "the JSON requirements --format json writes"),
]


def _corpus():
    yield from _quantity_cases()
    for index, (header, source) in enumerate(BENCH_LOGS):
        yield pytest.param(["characterize", "log.csv", "--out", "rep"], {"log.csv": _log(header)},
                           source, id=f"bench-log-{index}")
    for index, (argv, files, source) in enumerate(ISSUE_37_CASES):
        yield pytest.param(argv, files, source, id=f"issue-37-{index}")
    for option, value in AXIS_CASES:
        yield pytest.param(["sweep", f"{option}={value}"], {}, option, id=f"axis{option}={value}")
    for argv, source in OPTION_CASES:
        yield pytest.param(argv, {}, source, id=" ".join(argv))
    for index, (body, source) in enumerate(CONFIG_FILES):
        yield pytest.param(["requirements", "--config", "c.toml"], {"c.toml": body},
                           source, id=f"config-{index}")
    for command in ("sweep", "verify"):  # a [purchase] they do not use is checked all the same
        yield pytest.param([command, "--config", "c.toml", "--lever-arm", "0.1 m"],
                           {"c.toml": "[purchase]\ntemperature_range = 'abc'\n"},
                           ":2: purchase.temperature_range", id=f"purchase-in-{command}")
    for index, (name, body, source) in enumerate(ARRAY_FILES):
        for command in ("requirements", "array", "verify", "sweep"):
            yield pytest.param([command, "--array", name], {name: body}, source,
                               id=f"array-{index}-{command}")
    for index, (body, source) in enumerate(SHEET_FILES):
        yield pytest.param(["plan", "--sheet", "s.json", "--array", str(EXAMPLE_UNIT),
                            "--noise-density", "25 ug/rtHz"], {"s.json": body}, source,
                           id=f"sheet-{index}")
    for index, (body, source) in enumerate(STUDY_FILES):
        yield pytest.param(["run", "s.toml"], {"s.toml": body}, source, id=f"study-{index}")


CORPUS = list(_corpus())


def _tree(root):
    """Everything below ``root``: path -> content (files), target (links) or None (folders)."""
    found = {}
    for folder, dirs, files in os.walk(root):
        for name in dirs + files:
            path = os.path.join(folder, name)
            if os.path.islink(path):
                found[path] = ("link", os.readlink(path))
            elif os.path.isdir(path):
                found[path] = None
            else:
                with open(path, "rb") as handle:
                    found[path] = handle.read()
    return found


@pytest.fixture
def workspace(tmp_path, monkeypatch):
    """A project folder holding what the user owns: a study, a folder, a CSV, a link."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ok.toml").write_text(STUDY, "utf-8")
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder" / "keep.txt").write_text("mine", "utf-8")
    (tmp_path / "user.csv").write_text("my,own,data\n1,2,3\n", "utf-8")
    (tmp_path / "link.csv").symlink_to(tmp_path / "user.csv")
    return tmp_path


def test_accept_reads_a_sheet_only_with_every_tolerance_line(tmp_path):
    """accept certifies the unit over all six tolerances (plan needs only ε and η): a sheet
    without its bias line is refused, not a KeyError."""
    from gfimu_design.errors import InputError
    from gfimu_design.io.sheet_records import load_sheet

    path = tmp_path / "s.json"
    path.write_text(_sheet(sheet=SHEET["sheet"][1:]), "utf-8")
    with pytest.raises(InputError, match="bias_m_s2 missing"):
        load_sheet(str(path))
    path.write_text(_sheet(), "utf-8")
    assert set(load_sheet(str(path))["lines"]) == {line["key"] for line in SHEET["sheet"]}


def test_the_corpus_is_large():
    assert len(CORPUS) >= 300


@pytest.mark.parametrize("argv, files, source", CORPUS)
def test_bad_input(workspace, capsys, argv, files, source):
    for name, body in files.items():
        path = workspace / name
        path.write_bytes(body) if isinstance(body, bytes) else path.write_text(body, "utf-8")
    before = _tree(workspace)
    status = main(argv)
    out, err = capsys.readouterr()
    assert status == 2, err
    assert out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("gfimu-design: error: ")
    assert source in err, err
    assert _tree(workspace) == before, "something was written or removed"
