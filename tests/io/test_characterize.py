"""A part from its bench log (issue 24 item 6): the noise density in the sheet's convention
(σ = N·√B, one-sided: σ_A(τ) = N/√(2τ) for white noise), the bias instability, the record
a stated uncertainty needs, and a catalogue entry the parts check reads; tested on
synthetic logs of known white noise and bias random walk."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest

from gfimu_design.cli import main
from gfimu_design.derivation.characterization import (
    BOUND,
    CONFIDENCE,
    FLICKER_FACTOR,
    RESOLVED,
    UNRESOLVED,
    allan_deviation,
    characterize,
    confidence_interval,
)
from gfimu_design.io.parts_catalogue import load_catalogue

G = 9.80665
UG = 1e-6 * G
RATE = 200.0


def _log(seconds: float, density: float, walk: float, seed: int) -> np.ndarray:
    """Samples at RATE of white noise of one-sided density ``density`` (σ = N·√(f/2)) and a
    bias random walk of ``walk`` (m/s²/√s)."""
    rng = np.random.default_rng(seed)
    count = int(seconds * RATE)
    return (rng.normal(size=count) * density * np.sqrt(RATE / 2)
            + np.cumsum(rng.normal(size=count)) * walk / np.sqrt(RATE))


@pytest.mark.parametrize("density, walk, seed", [(25 * UG, 0.0, 1), (80 * UG, 0.0, 2),
                                                  (25 * UG, 1 * UG, 3), (80 * UG, 5 * UG, 4)])
def test_the_noise_density_of_a_known_log_within_ten_percent(density, walk, seed):
    """White noise with and without a bias random walk, 10 minutes at 200 Hz: the density
    within ±10 % (the issue's tolerance; a 10-minute log's white part averages thousands of
    clusters, good to about 1 %)."""
    found = characterize(_log(600.0, density, walk, seed), RATE)
    assert found["noise_density_m_s2_per_rthz"] == pytest.approx(density, rel=0.10)


def test_the_bias_instability_is_the_curves_minimum_and_white_noise_has_none_in_the_record():
    """White noise alone falls to the end of what the record knows: its 'instability' is an
    upper bound only (flagged, above that τ's deviation by 3σ); with a random walk the curve
    turns up, the minimum lies inside and the figure is that minimum over 0.664."""
    white = characterize(_log(600.0, 25 * UG, 0.0, 5), RATE)
    assert white["bias_instability_is_upper_bound"]
    assert white["bias_instability_status"] == BOUND
    walked = characterize(_log(600.0, 25 * UG, 5 * UG, 6), RATE)
    assert not walked["bias_instability_is_upper_bound"]
    assert walked["bias_instability_status"] == RESOLVED
    assert walked["bias_instability_m_s2"] == pytest.approx(
        walked["allan_deviation"].min() / FLICKER_FACTOR, rel=1e-12)
    tau = walked["bias_instability_tau_s"]
    assert walked["record_length_needed_s"] == pytest.approx(tau * (1 + 1 / (2 * 0.1**2)))


@pytest.mark.parametrize("walk, seed", [(20 * UG, 1), (20 * UG, 2), (20 * UG, 3), (20 * UG, 4)])
def test_a_bias_random_walk_is_read_where_the_curve_rises_within_25_percent(walk, seed):
    """White noise of 25 µg/√Hz and a walk K = 20 µg/√s (σ_A = K·√(τ/3)), 10 minutes: K
    within ±25 % (the curve rises over the record's last octaves, each known to 10-25 %:
    seen within 0.86-1.21 of K over 30 seeds; a walk of 5 µg/√s, which rises only past
    10 s, within 0.6-1.3 in 29 of 30); none read from white noise alone (30 of 30)."""
    found = characterize(_log(600.0, 25 * UG, walk, seed), RATE)
    assert found["bias_random_walk_m_s2_per_rts"] == pytest.approx(walk, rel=0.25)
    assert characterize(_log(600.0, 25 * UG, 0.0, seed), RATE)[
        "bias_random_walk_m_s2_per_rts"] is None


@pytest.mark.slow
def test_the_confidence_intervals_cover_the_true_deviation_as_often_as_they_say():
    """200 records of white noise (60 s at 200 Hz), whose true deviation is N/√(2τ): at each
    τ of at least 9 clusters, the 68.3 % interval holds it in 68.3 % ± 10 % of the records
    (3 binomial σ of 200 draws)."""
    density, coverage = 25 * UG, []
    for seed in range(200):
        values = _log(60.0, density, 0.0, 1000 + seed)
        taus, deviations = allan_deviation(values, RATE)
        low, high = confidence_interval(taus, deviations, len(values), RATE)
        truth = density / np.sqrt(2 * taus)
        coverage.append(((low <= truth) & (truth <= high))[taus <= 60.0 / 10])
    held = np.mean(coverage, axis=0)
    assert np.all(np.abs(held - CONFIDENCE) <= 0.10), held


def _write(path, columns: dict):
    pd.DataFrame(columns).to_csv(path, index=False)
    return path


def test_characterize_writes_a_report_and_a_catalogue_entry_parts_reads(tmp_path, capsys):
    """Two axes, one in mg: the worst (noisier) axis gives the entry's density; the entry
    loads as a catalogue part; the report folder holds the plot, the table and the entry."""
    count = int(300 * RATE)
    log = _write(tmp_path / "bench.csv", {
        "time [s]": np.arange(count) / RATE, "x": _log(300.0, 40 * UG, 0.0, 7),
        "y [mg]": _log(300.0, 20 * UG, 0.0, 8) / (1e-3 * G)})
    out = tmp_path / "report"
    assert main(["characterize", str(log), "--range", "8 g", "--name", 'our "355"',
                 "--out", str(out), "--format", "json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["worst_axis"] == "x"
    assert record["noise_density_m_s2_per_rthz"] == pytest.approx(40 * UG, rel=0.10)
    y = next(row for row in record["axes"] if row["axis"] == "y")
    assert y["noise_density_m_s2_per_rthz"] == pytest.approx(20 * UG, rel=0.10)
    (part,) = load_catalogue(out / "part.toml")
    assert part.name == 'our "355"' and part.axes == 2
    assert part.figure("noise_density").value == pytest.approx(
        record["noise_density_m_s2_per_rthz"], rel=1e-3)
    page = (out / "report.html").read_text("utf-8")
    assert "<svg" in page and "[[part]]" in page
    assert "p.lead" in page and '<p class="lead">Worst axis x: noise density' in page  # styled
    assert "mathdefault" not in page  # log ticks in plain numbers, not raw mathtext
    shown = re.sub(r"<svg.*?</svg>|<pre.*?</pre>|<style>.*?</style>", "", page, flags=re.S)
    assert not re.search(r"\d\.\d{5,}", shown)  # read-outs rounded as datasheets print
    curve = pd.read_csv(out / "allan.csv")
    assert (curve.allan_deviation_low_m_s2 < curve.allan_deviation_m_s2).all()
    assert (curve.allan_deviation_m_s2 < curve.allan_deviation_high_m_s2).all()
    assert {"allan.csv", "part.toml", "report.html", "manifest.json"} <= {
        p.name for p in out.iterdir()}
    assert main(["characterize", str(log), "--out", str(out)]) == 0  # its own: replaced
    (out / "mine.txt").write_text("mine", encoding="utf-8")
    assert main(["characterize", str(log), "--out", str(out)]) == 2  # not its own
    assert (out / "mine.txt").read_text("utf-8") == "mine"


@pytest.mark.parametrize("columns, field", [
    ({"time [s]": [0.0, 1.0]}, "log"),
    ({"time [s]": np.arange(100) / RATE, "x [kg]": np.zeros(100)}, "column 'x [kg]'"),
    ({"time [s]": np.r_[np.arange(99), 150.0] / RATE, "x": np.zeros(100)}, "time [s]"),
    ({"time [s]": np.arange(100) / RATE, "x": ["a", *np.zeros(99)]}, "column 'x'"),
    ({"time [s]": np.arange(10) / RATE, "x": np.zeros(10)}, "log"),
])
def test_a_malformed_log_names_the_column(tmp_path, capsys, columns, field):
    log = _write(tmp_path / "bad.csv", columns)
    assert main(["characterize", str(log)]) == 2
    error = capsys.readouterr().err
    assert field in error and "Traceback" not in error


def _flicker(seconds: float, white: float, floor: float, seed: int) -> np.ndarray:
    """White noise of density ``white`` plus flicker noise whose Allan floor is ``floor``
    (one-sided PSD h/f with σ_A² = 2·ln 2·h), shaped in the frequency domain, at RATE."""
    rng = np.random.default_rng(seed)
    count = int(seconds * RATE)
    frequency = np.fft.rfftfreq(count, 1.0 / RATE)[1:]
    level = floor**2 / (2.0 * np.log(2.0))
    shape = np.sqrt(level / frequency * RATE * count / 4.0)
    spectrum = np.concatenate([[0.0], (rng.normal(size=len(frequency))
                                       + 1j * rng.normal(size=len(frequency))) * shape])
    return rng.normal(size=count) * white * np.sqrt(RATE / 2) + np.fft.irfft(spectrum, count)


@pytest.mark.parametrize("seconds", [60.0, 600.0])
def test_an_upper_bound_is_one(seconds):
    """Issue 36, item 4: a bias instability labelled an upper bound was 0.65–0.72 of the true
    value in 2 of 8 records (read where about two clusters remain). Flicker noise of a known
    floor under white noise, 8 records each of 1 and 10 minutes at 200 Hz: every figure
    labelled an upper bound is at least the true instability (floor/0.664); every figure is
    read where the record knows the curve to 25 % (1σ) or not at all."""
    floor = 20 * UG
    truth = floor / FLICKER_FACTOR
    statuses = []
    for seed in range(8):
        found = characterize(_flicker(seconds, 100 * UG, floor, seed), RATE)
        statuses.append(found["bias_instability_status"])
        if found["bias_instability_status"] == BOUND:
            assert found["bias_instability_m_s2"] >= truth
        elif found["bias_instability_status"] == UNRESOLVED:
            assert found["bias_instability_m_s2"] is None
    assert BOUND in statuses


def test_a_record_too_short_says_so_and_what_it_needs():
    """Eight samples: no τ is known to 25 % (the shortest has seven clusters); nothing is
    claimed, and the record it needs is longer than the one given."""
    found = characterize(_log(8 / RATE, 25 * UG, 0.0, 9), RATE)
    assert found["bias_instability_status"] == UNRESOLVED
    assert found["bias_instability_m_s2"] is None
    assert found["record_length_needed_s"] > found["record_length_s"]


@pytest.mark.parametrize("header", ["=1+2", "@SUM", "+cmd|' /C calc'!A0", "-2+3"])
def test_an_axis_header_never_reaches_allan_csv_as_a_formula(tmp_path, header):
    """Issue 37: an axis named like a formula is written to allan.csv with a leading quote,
    as every other CSV the tool writes."""
    log = _write(tmp_path / "b.csv", {"t": np.arange(2000) / RATE,
                                      header: _log(10.0, 25 * UG, 0.0, 11)})
    assert main(["characterize", str(log), "--out", str(tmp_path / "rep")]) == 0
    axes = set(pd.read_csv(tmp_path / "rep" / "allan.csv").axis)
    assert axes == {"'" + header}


def test_a_pipe_is_refused_at_once_and_a_mathtext_header_is_drawn_as_written(tmp_path, capsys):
    """Issue 37: a bench log that is a pipe nobody writes hung, and an axis named '$\\frac{a$'
    crashed the plot; the pipe is refused before it is opened (exit 2, one line), and the
    header is drawn as text."""
    import os

    fifo = tmp_path / "log.csv"
    os.mkfifo(fifo)
    assert main(["characterize", str(fifo)]) == 2
    assert "not a pipe" in capsys.readouterr().err
    log = _write(tmp_path / "m.csv", {"t": np.arange(2000) / RATE,
                                      "$\\frac{a$": _log(10.0, 25 * UG, 0.0, 12)})
    assert main(["characterize", str(log), "--out", str(tmp_path / "rep")]) == 0
    assert (tmp_path / "rep" / "report.html").is_file()
