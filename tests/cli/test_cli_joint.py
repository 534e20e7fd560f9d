"""The joint grade on the command line: `requirements --bound joint` (the witness contract),
`verify --bounds joint` (met, margin at most 1.02×) and `verify --witness FILE`."""

import json

import numpy as np
import pytest

from gfimu_design.cli import main
from gfimu_design.physics.witness import WITNESS_KEYS, replay

POINT = ["--specific-force", "0", "--lever-arm", "0.1 m"]


def _run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.slow
def test_requirements_joint_gives_the_witness_contract(capsys, tmp_path):
    status, out, err = _run(capsys, "requirements", "--bound", "joint", *POINT,
                            "--format", "json")
    assert status == 0, err
    data = json.loads(out)
    assert data["bound"] == "joint" and data["path"] == "exchange"
    rate_error = data["rate_error_rad_s"]
    assert data["certified_upper_rad_s"] <= rate_error
    assert data["witness_rate_error_rad_s"] >= 0.98 * rate_error
    shares = data["tolerance_shares"]  # issue 39 item 4: ranked, adding up to 100 %
    assert sum(s["share"] for s in shares) == pytest.approx(1.0, rel=1e-12)
    status, text, _ = _run(capsys, "requirements", "--bound", "joint", *POINT)
    listed = text[text.index("What the worst error comes from"):].splitlines()[1:7]
    assert [float(line.split()[-2]) for line in listed] == pytest.approx(
        [100 * s["share"] for s in shares], abs=0.05)  # printed to 0.1 %
    witness = data["witness"]
    assert set(WITNESS_KEYS) <= set(witness)
    n = len(witness["positions_m"])
    assert n == 6 and all(len(row) == 3 for row in witness["axes"])
    assert len(witness["reading_errors_m_s2"]) == n and witness["component"] in (0, 1, 2)
    path = tmp_path / "sheet.json"
    path.write_text(out, encoding="utf-8")
    status, out, err = _run(capsys, "verify", "--witness", str(path), "--format", "json")
    assert status == 0, err
    assert json.loads(out)["agrees"] is True
    witness["rate_error_rad_s"] *= 0.5  # a witness that claims what it does not replay
    path.write_text(json.dumps(witness), encoding="utf-8")
    status, _, err = _run(capsys, "verify", "--witness", str(path))
    assert status == 5 and "does not replay" in err


def test_verify_joint_reads_met_with_a_margin_of_at_most_1_02(capsys):
    status, out, err = _run(capsys, "verify", "--bounds", "joint", *POINT, "--units", "20",
                            "--states", "50", "--adversarial", "600", "--format", "json")
    assert status == 0, err
    rows = {row["draws"]: row for row in json.loads(out)["rows"]}
    assert rows["all"]["verdict"].startswith("met")
    assert 1.0 <= rows["all"]["margin"] <= 1.02
    assert rows["witness"]["samples"] == 1


def test_bad_witness_file_is_one_line_exit_2(capsys, tmp_path):
    path = tmp_path / "w.json"
    path.write_text("{not json", encoding="utf-8")
    status, out, err = _run(capsys, "verify", "--witness", str(path))
    assert status == 2 and out == "" and err.count("\n") == 1 and "--witness" in err


def test_requirements_puts_the_joint_sheet_beside_the_chosen_grade(capsys):
    """Item 6: a `paper` sheet's output carries the joint sheet of the same point, each
    tolerance looser by its factor (joint / chosen, all > 1 on the default design) and the
    cost ratio; `--no-joint-sheet` leaves it out, and a root-sum-square sheet (statistical,
    not a bound) has none."""
    status, out, err = _run(capsys, "requirements", "--bound", "paper", "--format", "json")
    assert status == 0, err
    data = json.loads(out)
    assert data["joint_status"] == "optimal" and "joint_reason" not in data
    for name, key in (("bias", "bias_m_s2"), ("misalignment", "misalignment_tol_rad")):
        assert data[f"joint_looser_{name}"] == data[f"joint_{key}"] / data[key] > 1.0
    assert data["joint_cost_ratio"] == data["cost"] / data["joint_cost"] > 1.0
    status, out, _ = _run(capsys, "requirements", "--bound", "paper")
    assert "The joint grade's sheet beside it" in out and "looser than this sheet by" in out
    for argv in (["--bound", "paper", "--no-joint-sheet"], ["--combination", "rss"]):
        status, out, err = _run(capsys, "requirements", *argv, "--format", "json")
        assert status == 0, err
        assert not any(key.startswith("joint_") for key in json.loads(out))


def _retilted(witness, index, tilt):
    """The witness with accelerometer ``index``'s axis tilted from nominal by the vector
    ``tilt`` (⊥ its nominal axis) instead, and its reading error the largest the sheet allows
    at that axis, with the witness's sign (b + s·|a·e*| + c·|a⊥| + kσ at the real position):
    a legal unit, as hard as the sheet permits."""
    from gfimu_design.physics.array import tilted_axes
    from gfimu_design.physics.readings import Motion, specific_force_at

    t = witness["tolerances"]
    axis = tilted_axes(np.array(witness["nominal_axes"][index]), np.asarray(tilt))
    motion = Motion(witness["specific_force_m_s2"], witness["omega_rad_s"],
                    witness["angular_accel_rad_s2"])
    force = specific_force_at(motion, np.array(witness["positions_m"][index:index + 1]))[0, 0]
    along = force @ axis
    largest = (t["bias_m_s2"] + t["scale_factor"] * abs(along) + t["noise_k_sigma_m_s2"]
               + t["cross_axis"] * np.linalg.norm(force - along * axis))
    axes = [list(row) for row in witness["axes"]]
    errors = list(witness["reading_errors_m_s2"])
    axes[index], errors[index] = axis.tolist(), float(np.sign(errors[index]) * largest)
    return {**witness, "axes": axes, "reading_errors_m_s2": errors}


def _legality(capsys, tmp_path, witness):
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(witness), encoding="utf-8")
    status, out, err = _run(capsys, "verify", "--witness", str(path), "--format", "json")
    return status, (json.loads(out) if out else {}), err


@pytest.mark.slow
def test_verify_witness_says_whether_the_unit_is_legal_apart_from_its_replay(capsys, tmp_path):
    """The witness records its sheet's box; ``verify --witness`` checks it against the cone
    of misalignment (the angle to nominal, whatever its direction), the position ball and
    the reading errors, and says so apart from whether it replays: a tilt of ε at another
    azimuth is legal, a tilt of 1.01·ε is not (exit 5, named), either way replayed."""
    status, out, err = _run(capsys, "requirements", "--bound", "joint", *POINT,
                            "--format", "json")
    witness = json.loads(out)["witness"]
    eps = witness["tolerances"]["misalignment_tol_rad"]
    nominal = np.array(witness["nominal_axes"][1])  # +Y: where the paper's μ moves nothing
    across = np.cross(nominal, [0.3, 0.1, 0.9])
    across /= np.linalg.norm(across)
    for scale, legal in ((1.0, True), (1.01, False)):
        edited = _retilted(witness, 1, scale * eps * across)
        edited["rate_error_rad_s"] = replay(edited)
        status, data, err = _legality(capsys, tmp_path, edited)
        assert data["agrees"] is True and data["legal"] is legal, err
        assert status == (0 if legal else 5)
        assert legal or ("accelerometer 2: misalignment" in err and "not a legal" in err)
    bold = {**witness, "reading_errors_m_s2": [2 * x for x in witness["reading_errors_m_s2"]]}
    bold["rate_error_rad_s"] = replay(bold)
    status, data, err = _legality(capsys, tmp_path, bold)
    assert status == 5 and data["legal"] is False and "reading error" in data["illegal"]


@pytest.mark.slow
@pytest.mark.parametrize("layout_name", ["six", "nine", "tetrahedron", "near_y"])
def test_no_tilt_at_any_azimuth_exceeds_the_certified_sheet(layout_name):
    """The attack that found the (λ, μ) box too small: the joint sheet's own witness, each
    accelerometer's tilt turned to every azimuth (24 of them, at exactly ε, and at ε/2),
    the worst azimuth of each taken together, then every accelerometer given a random legal
    tilt (200 units): no replay exceeds the certified upper bound, which is at most Δω*.
    For the built-in layouts and for an array of axes 1e-3 rad from ±Y."""
    import gfimu_design as g
    from gfimu_design.physics.array import AccelerometerArray, axis_frame
    from gfimu_design.physics.builtin_layouts import layout

    if layout_name == "near_y":
        six = layout("six")
        lean = np.array([1e-3, 0.0, 0.0])
        axes = six.axes + np.where(np.abs(six.axes[:, 1:2]) > 0.5, lean, 0.0)
        array = AccelerometerArray(six.positions, axes / np.linalg.norm(axes, axis=1,
                                                                         keepdims=True))
        designs = g.Designs(0.1, 4 * np.pi, np.radians(1.0), 9.80665, 10 * np.pi,
                            convention="exact", layout=array)
    else:
        designs = g.Designs(0.1, 4 * np.pi, np.radians(1.0), 9.80665, 10 * np.pi,
                            convention="exact", layout=layout(layout_name))
    from dataclasses import replace

    from gfimu_design.derivation.allocation import allocate_in_grade

    table, (witness,) = allocate_in_grade(replace(designs, bound="joint"))
    upper, rate_error = table.certified_upper_rad_s[0], table.rate_error_rad_s[0]
    assert upper <= rate_error
    eps = witness["tolerances"]["misalignment_tol_rad"]
    nominal = np.array(witness["nominal_axes"])
    u, w = axis_frame(nominal)
    azimuths = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    worst = dict(witness)
    for i in range(len(nominal)):
        tried = [_retilted(worst, i, size * eps * (np.cos(a) * u[i] + np.sin(a) * w[i]))
                 for a in azimuths for size in (1.0, 0.5)]
        errors = [replay(unit) for unit in tried]
        assert max(errors) <= upper * (1 + 1e-9)
        worst = tried[int(np.argmax(errors))]
    assert replay(worst) <= upper * (1 + 1e-9)
    rng = np.random.default_rng(3)
    for _ in range(200):
        turn = rng.uniform(0, 2 * np.pi, len(nominal))[:, None]
        size = eps * np.sqrt(rng.uniform(size=(len(nominal), 1)))
        unit = dict(witness)
        for i in range(len(nominal)):
            unit = _retilted(unit, i, size[i] * (np.cos(turn[i]) * u[i] + np.sin(turn[i]) * w[i]))
        assert replay(unit) <= upper * (1 + 1e-9)


@pytest.fixture(scope="module")
def witness_record():
    """A requirements JSON of the joint grade, with its witness (made once)."""
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["requirements", "--bound", "joint", *POINT, "--format", "json"]) == 0
    return json.loads(out.getvalue())


BAD_WITNESSES = [
    ("claim as text", lambda w: {**w, "rate_error_rad_s": "abc"}),
    ("claim null", lambda w: {**w, "rate_error_rad_s": None}),
    ("claim a list", lambda w: {**w, "rate_error_rad_s": [1.0]}),
    ("component 1.7", lambda w: {**w, "component": 1.7}),
    ("component true", lambda w: {**w, "component": True}),
    ("component -1", lambda w: {**w, "component": -1}),
    ("component NaN", lambda w: {**w, "component": float("nan")}),
    ("a NaN position", lambda w: {**w, "positions_m": [[float("nan"), 0, 0],
                                                        *w["positions_m"][1:]]}),
    ("2-column positions", lambda w: {**w, "positions_m": [p[:2] for p in w["positions_m"]]}),
    ("one axis short", lambda w: {**w, "axes": w["axes"][1:]}),
    ("a key missing", lambda w: {k: v for k, v in w.items() if k != "axes"}),
    ("tolerances as text", lambda w: {**w, "tolerances": "tight"}),
    ("a negative tolerance", lambda w: {**w, "tolerances": {**w["tolerances"],
                                                            "position_tol_m": -1.0}}),
    # issue 37: a zero or half-length axis is a malformed file, not an illegal unit (exit 5)
    ("a zero axis", lambda w: {**w, "axes": [[0.0, 0.0, 0.0], *w["axes"][1:]]}),
    ("a half-length nominal axis", lambda w: {**w, "nominal_axes": [
        [0.5 * x for x in w["nominal_axes"][0]], *w["nominal_axes"][1:]]}),
    # finite, but the replay's ω²·r would overflow: malformed, not "does not replay"
    ("a rate of 1e308 rad/s", lambda w: {**w, "omega_rad_s": [1e308, 0.0, 0.0]}),
    ("a position 1e200 m out", lambda w: {**w, "positions_m": [[1e200, 0, 0],
                                                                *w["positions_m"][1:]]}),
]


@pytest.mark.parametrize("edit", [e for _, e in BAD_WITNESSES], ids=[n for n, _ in BAD_WITNESSES])
def test_a_malformed_witness_is_bad_input_exit_2(capsys, tmp_path, witness_record, edit):
    """Every way a witness can break its contract is one line naming --witness and what
    was expected, exit 2 — not an internal error, not "does not replay"."""
    path = tmp_path / "witness.json"
    path.write_text(json.dumps(edit(witness_record["witness"])), encoding="utf-8")
    status, out, err = _run(capsys, "verify", "--witness", str(path))
    assert status == 2 and out == "" and err.count("\n") == 1 and "--witness" in err, err


@pytest.mark.parametrize("body", [b"[" * 100_000 + b"]" * 100_000, b" " * (10**7 + 1)],
                         ids=["nested 100,000 deep", "past the 10 MB limit"])
def test_a_witness_file_too_deep_or_too_big_is_refused(capsys, tmp_path, body):
    path = tmp_path / "witness.json"
    path.write_bytes(body)
    status, out, err = _run(capsys, "verify", "--witness", str(path))
    assert status == 2 and err.count("\n") == 1 and str(path) in err, err


def test_a_fifo_is_refused_without_waiting_for_a_writer(capsys, tmp_path):
    """A pipe as an input file would block forever (no writer) or never end: refused."""
    import os

    fifo = tmp_path / "witness.json"
    os.mkfifo(fifo)
    status, out, err = _run(capsys, "verify", "--witness", str(fifo))
    assert status == 2 and "regular" in err
    status, out, err = _run(capsys, "requirements", "--config", str(fifo))
    assert status == 2 and "regular" in err
