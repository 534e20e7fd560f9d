"""The ``characterize`` command: a part's noise density, bias instability and the record
they need, from its bench log (:mod:`gfimu_design.derivation.characterization`), and the
catalogue entry a ``parts`` or ``choose`` run reads."""

from __future__ import annotations

from ..errors import InputError
from .options import Command
from .output import Output, plain

AXIS_TABLE_KEYS = ["axis", "noise_density_m_s2_per_rthz", "bias_instability_m_s2",
                   "bias_instability_tau_s", "bias_instability_status",
                   "bias_random_walk_m_s2_per_rts", "record_length_s", "record_length_needed_s"]
CURVE_KEYS = ("taus_s", "allan_deviation", "allan_low", "allan_high")


def _uncertainty(args) -> float:
    """``--uncertainty`` (default 10 %), and ``--range`` and ``--out`` checked: before any
    work."""
    from ..io.fields import quantity
    from ..io.output_paths import check_report_folder
    from ..io.units import ACCELERATION, RATIO
    from ..physics.checks import positive

    uncertainty = (quantity(args.uncertainty, "uncertainty", RATIO, positive)
                   if args.uncertainty is not None else 0.1)
    if not uncertainty < 1.0:
        raise InputError("uncertainty", "a fraction below 1 (e.g. '10 %')", args.uncertainty,
                         "--uncertainty")
    if args.range is not None:
        quantity(args.range, "range", ACCELERATION, positive)
    if args.out is not None:
        check_report_folder(args.out)
    return uncertainty


def _check_name(name: str) -> None:
    """The part's name: printable text that is not empty (its catalogue entry must read
    back: TOML refuses a control character, the catalogue an empty name)."""
    import re

    if not name.strip() or re.search(r"[\x00-\x1f\x7f]", name):
        raise InputError("name", "a part name of printable text, not empty", name, "--name")


def _characterize(args):
    from ..derivation.characterization import characterize
    from ..io.bench_logs import read_log
    from ..reporting.characterization_report import catalogue_entry, write_characterization

    uncertainty = _uncertainty(args)
    _check_name(args.name)
    log = read_log(args.log)
    axes = {name: characterize(values, log.rate_hz, uncertainty)
            for name, values in log.axes.items()}
    worst = max(axes, key=lambda name: axes[name]["noise_density_m_s2_per_rthz"])
    rows = [{"axis": name, **{key: plain(value) for key, value in figures.items()
                              if key not in CURVE_KEYS}}
            for name, figures in axes.items()]
    entry = None if args.range is None else catalogue_entry(
        args.name, args.range, log.path, axes, worst, log.samples, log.rate_hz)
    record = {"log": log.path, "samples": log.samples, "rate_hz": log.rate_hz,
              "uncertainty": uncertainty, "worst_axis": worst,
              **{key: rows[list(axes).index(worst)][key] for key in AXIS_TABLE_KEYS[1:]},
              "catalogue_entry": entry}
    message = "" if entry else "no catalogue entry: give the part's range (--range) for one"
    if args.out is not None:
        written = write_characterization(args.out, {**record, "axes": rows}, axes, entry)
        message = "; ".join(filter(None, [message, f"the report is in {written}"]))
    return Output(record, rows, "axes", row_keys=AXIS_TABLE_KEYS, message=message)


def _setup_characterize(p):
    p.add_argument("log", metavar="LOG.csv",
                   help="a bench log at rest: time in s, then one column per axis (m/s² "
                        "unless the header names a unit: 'x [mg]')")
    p.add_argument("--name", default="characterized part",
                   help="the part's name in the catalogue entry")
    p.add_argument("--range", metavar="RANGE",
                   help="the part's full-scale range ('8 g'): with it, a catalogue entry")
    p.add_argument("--uncertainty", metavar="FRACTION",
                   help="relative 1σ uncertainty of the Allan deviation at the bias "
                        "instability's τ that the needed record length is for (default 10 %%)")
    p.add_argument("--out", metavar="DIR",
                   help="also write a report folder: report.html (plot and table), "
                        "allan.csv, part.toml")


COMMANDS = (
    Command("characterize", "a part's noise density and bias instability from its bench log "
                            "(Allan deviation), and a catalogue entry",
            _setup_characterize, _characterize,
            "characterize bench.csv --name 'our ADXL355' --range '8 g' --out reports/bench"),
)
