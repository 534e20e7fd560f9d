"""The ``calibrate`` command: a built unit's accelerometers calibrated from its own recording
(:mod:`gfimu_design.derivation.self_calibration`): bias, scale factor, real axis and real
position, each with its standard deviation; ``--out`` writes the calibrated unit as an
array file the other commands read."""

from __future__ import annotations

from .options import Command
from .output import Output

ACCELEROMETER_KEYS = ["column", "bias_m_s2", "bias_m_s2_sd", "scale_factor",
                      "scale_factor_sd", "misalignment_rad", "misalignment_rad_sd",
                      "position_error_m", "position_error_m_sd"]


def _gravity(args) -> float:
    from ..io.fields import quantity
    from ..io.units import ACCELERATION
    from ..physics.checks import positive

    return quantity(args.gravity, "gravity", ACCELERATION, positive)


def _written(args, unit, record: dict) -> str:
    """The calibrated unit written to ``--out`` (its positions nominal where they were not
    estimated; its gyroscopes' axes turned into the accelerometers' frame where that turn was
    estimated), in words."""
    import dataclasses

    import numpy as np

    from ..derivation.self_calibration import rotation_matrix
    from ..io.unit_files import unit_text, write_unit

    rows = record["accelerometers"]
    calibration = {key: [row[key] for row in rows] for key in (
        "bias_m_s2", "bias_m_s2_sd", "scale_factor", "scale_factor_sd", "misalignment_rad",
        "misalignment_rad_sd", "position_error_m", "position_error_m_sd",
        "noise_density_m_s2_per_rthz")}
    if record["position_size_from_recording"] is False:  # what accept must not take as known
        calibration["position_size_from_recording"] = [0.0] * len(rows)
    if record["gyro_frame_rad"] is not None:
        turn = rotation_matrix(np.asarray(record["gyro_frame_rad"]))
        unit = dataclasses.replace(unit, gyro_axes=unit.gyro_axes @ turn.T)
    text = unit_text(unit, f"{unit.array.size} accelerometers calibrated from "
                           f"{args.recording}", np.array([r["position_m"] for r in rows]),
                     np.array([r["axis"] for r in rows]), calibration)
    return f"the calibrated unit is in {write_unit(args.out, text)}"


def _calibrate(args):
    from ..derivation.self_calibration import calibrate
    from ..io.output_paths import check_table_file
    from ..io.recordings import read_recording
    from ..io.unit_files import ARRAY_HEADER, load_unit

    gravity = _gravity(args)
    unit = load_unit(args.array)
    if args.out is not None:
        check_table_file(args.out, ARRAY_HEADER)  # before any work
    t, readings, gyro = read_recording(args.recording, unit)
    record = calibrate(t, readings, unit, gyro, gravity)
    said = [record["positions_note"]] if record["positions_note"] else []
    if args.out is not None:
        said.append(_written(args, unit, record))
    rows = record["accelerometers"]
    shown = [{**row, "scale_factor": row["scale_factor"] - 1.0} for row in rows]  # as an error
    return Output({key: value for key, value in record.items() if key != "accelerometers"},
                  rows, "accelerometers", row_keys=ACCELEROMETER_KEYS, flat_rows=shown,
                  message="; ".join(said))


def _setup_calibrate(p):
    p.add_argument("recording", metavar="LOG.csv",
                   help="the unit's recording: a time column (s) first, one column per "
                        "accelerometer (m/s²) and, optionally, per gyroscope (rad/s); plain "
                        "or .gz; static poses first (found automatically), then a rotating "
                        "phase")
    p.add_argument("--array", required=True, metavar="UNIT.toml",
                   help="the unit: an array file that names each accelerometer's column and, "
                        "optionally, the reference gyroscopes (gfimu_design/io/unit_files.py;"
                        " examples/mimu4444.toml) (required)")
    p.add_argument("--gravity", default="9.80665 m/s^2", metavar="Q",
                   help="the magnitude of gravity where the unit was recorded")
    p.add_argument("--out", metavar="UNIT.toml",
                   help="also write the calibrated unit as an array file (new, empty, or one "
                        "this tool wrote)")


COMMANDS = (
    Command("calibrate", "a built unit's accelerometers calibrated from its own recording: "
                         "bias, scale factor, real axis and position, each with its σ",
            _setup_calibrate, _calibrate,
            "calibrate exp1.csv.gz --array examples/mimu4444.toml --out unit.toml"),
)
