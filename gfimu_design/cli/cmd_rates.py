"""The ``rates`` command: a built unit's angular rate from its accelerometers alone, sample
by sample, beside its gyroscopes and the tool's predicted error
(:mod:`gfimu_design.derivation.array_rates`)."""

from __future__ import annotations

from .options import Command
from .output import Output

RATES_HEADER = "t_s,omega_x_rad_s"
"""How a rates table this tool wrote starts (``--out`` replaces only such a file)."""


def _table(t, found):
    """The samples as a table: time, the rate from the accelerometers, the gyroscopes' and
    the predicted 1σ, the rigid-body fit's rate and its own 1σ (each per component), the
    fit's residual, and whether a gyroscope saturates."""
    import pandas as pd

    columns = {"t_s": t}
    for name, key in (("omega", "omega"), ("reference", "reference"), ("sigma", "sigma"),
                      ("rigid_omega", "rigid_omega"), ("rigid_sigma", "rigid_sigma")):
        if found[key] is not None:
            for j, axis in enumerate("xyz"):
                columns[f"{name}_{axis}_rad_s"] = found[key][:, j]
    columns["rigid_residual_m_s2"] = found["rigid_residual"]
    if found["saturated"] is not None:
        columns["saturated"] = found["saturated"]
    return pd.DataFrame(columns)


def _report(args, t, found) -> str:
    """``--report DIR``: the rates page (its plot and summary) and the table, in words."""
    from ..io.output_paths import atomic_output, check_report_folder
    from ..reporting.rates_report import write_rates_report

    folder = check_report_folder(args.report, "--report")
    with atomic_output(folder, folder=True) as temporary:
        write_rates_report(temporary, args.recording, t, found, _table(t, found))
    return f"the report is in {folder}"


def _rates(args):
    from ..derivation.array_rates import array_rates
    from ..io.output_paths import check_report_folder, check_table_file
    from ..io.recordings import read_recording
    from ..io.table_files import encode, table_format, write_table
    from ..io.unit_files import load_unit

    unit = load_unit(args.array)
    if args.out is not None:
        table_format(args.out)
        check_table_file(args.out, RATES_HEADER)
    if args.report is not None:
        check_report_folder(args.report, "--report")
    t, readings, gyro = read_recording(args.recording, unit)
    found = array_rates(t, readings, unit, gyro, unit.calibration or {})
    said = [] if unit.calibration else ["the unit is not calibrated (no [array.calibration]):"
                                        " its readings are taken as read"]
    if args.out is not None:
        write_table(iter([encode(_table(t, found), table_format(args.out))]), args.out,
                    RATES_HEADER)
        said.append(f"the samples are in {args.out}")
    if args.report is not None:
        said.append(_report(args, t, found))
    return Output(found["summary"], message="; ".join(said))


def _setup_rates(p):
    p.add_argument("recording", metavar="LOG.csv",
                   help="the unit's recording (as calibrate reads it)")
    p.add_argument("--array", required=True, metavar="UNIT.toml",
                   help="the unit, calibrated (calibrate --out) or nominal (required)")
    p.add_argument("--out", metavar="FILE.csv",
                   help="also write every sample: time, the rate from the accelerometers, the "
                        "gyroscopes', the predicted 1σ, the rigid-body fit's, saturated")
    p.add_argument("--report", metavar="DIR",
                   help="also write a report folder: the plot and the summary")


COMMANDS = (
    Command("rates", "a built unit's angular rate from its accelerometers alone, beside its "
                     "gyroscopes and the predicted error", _setup_rates, _rates,
            "rates exp1.csv.gz --array unit.toml --report reports/rates"),
)
