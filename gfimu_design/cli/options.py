"""Option sets shared by the commands, and their values read back in SI.

A command is a :class:`Command`: its name and help, ``setup`` (adds its options to an
argparse parser) and ``action`` (parsed arguments -> :class:`~.output.Output`). Options of
the design fields are named after them (``lever_arm`` is ``--lever-arm``) and take
quantities with units (:mod:`gfimu_design.io.fields`).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import InputError
from ..execution.executors import EXECUTORS
from ..io.fields import FIELDS, quantity
from ..physics.accuracy import CONVENTIONS, DEFAULT_CONVENTION, DEFAULT_RELATIVE_ERROR
from ..physics.builtin_layouts import LAYOUTS
from ..physics.envelope import MotionEnvelope
from ..physics.grades import (
    BOUNDS,
    DEFAULT_BOUND,
    GRADES,
    JOINT_DEFAULT_SECONDS,
    PAPER_BOUND,
    YIELD_DEFAULT_SECONDS,
)


@dataclass(frozen=True)
class Command:
    """One subcommand: name, one-line help, its options, and what it does."""

    name: str
    help: str
    setup: Callable
    action: Callable
    example: str  # one command line, shown under --help and parsed by the tests


OPTION_GROUPS = {
    "envelope (the motion and the accuracy asked; write them once: gfimu-design init FILE, "
    "then --config FILE)": (
        "--config", "--omega-min", "--rate-error", "--specific-force", "--omega-max",
        "--angular-accel", "--noise-bandwidth", "--noise-sigmas"),
    "design (the array and its size)": (
        "--lever-arm", "--layout", "--array", "--housing", "--lever-arm-range", "--size-cost",
        "--layouts"),
    "grade (how the sheet is derived)": (
        "--bound", "--bounds", "--yield-fraction", "--yield-model", "--convention",
        "--combination", "--fix", "--limit", "--cost", "--method", "--no-joint-sheet",
        "--smallest-feasible"),
    "parts and calibration": (
        "--range-headroom", "--temperature", "--routes", "--catalogue",
        "--no-builtin-catalogue", "--assume"),
    "where the work runs": ("--executor", "--scheduler", "--workers"),
    "output": ("--out", "--report", "--format", "--quiet"),
}
"""The titled groups ``--help`` shows each command's options in (issue 39 item 6); an option
in none is the command's own, listed first under "options"."""
_GROUP_OF = {option: title for title, options in OPTION_GROUPS.items() for option in options}


class GroupedParser:
    """A command's parser as its setup sees it: each option added goes to its titled group
    (OPTION_GROUPS), groups made in that order as options first need them."""

    def __init__(self, parser):
        self.parser = parser
        self.groups: dict[str, object] = {}
        self.actions: dict[str, argparse.Action] = {}

    def _group(self, option: str):
        title = _GROUP_OF.get(option)
        if title is None:
            return self.parser
        if title not in self.groups:
            self.groups[title] = self.parser.add_argument_group(title)
        return self.groups[title]

    def add_argument(self, *names, **settings):
        action = self._group(names[0]).add_argument(*names, **settings)
        self.actions[names[0]] = action
        return action

    def hide(self, *options: str) -> None:
        """Leave ``options`` out of ``--help``: parsed still, so that a command can refuse
        them with a message saying what to do instead, but not offered."""
        for option in options:
            self.actions[option].help = argparse.SUPPRESS

    def add_mutually_exclusive_group(self, first: str, **settings):
        """A group of options of which one may be given, shown under ``first``'s title."""
        return self._group(first).add_mutually_exclusive_group(**settings)


def option_name(name: str) -> str:
    """The option of a field: ``lever_arm`` -> ``--lever-arm``."""
    return "--" + name.replace("_", "-")


def field_option(parser, name: str, required: bool = False, default=None, axis=False,
                 shown: str | None = None, also: tuple = ()):
    """An option for the design field ``name`` (a quantity, or a sweep axis); its help names
    the SI unit a bare number is in, examples with units, and the default (``shown`` where
    the option's own default is None because a file or the code supplies it); ``also``: other
    spellings of the option."""
    item = FIELDS[name]
    shape = "Q or START:STOP:N[:lin|log]" if axis else "Q"
    unit = item.kind.si_unit
    bare = "a plain ratio" if unit == "1" else f"in {unit}"
    text = f"{item.help}; a bare number is {bare}, or write e.g. {item.kind.examples}"
    if required:
        text += " (required)"
    elif shown is not None:
        text += f" (default: {shown})"
    parser.add_argument(option_name(name), *also, dest=name, required=required, default=default,
                        metavar=shape, help=text.replace("%", "%%"))  # argparse formats it


def value(args, name: str) -> float:
    """The SI value of option ``name``, checked."""
    try:
        return quantity(getattr(args, name), name)
    except InputError as err:
        raise err.at(option_name(name)) from None


def envelope(args) -> MotionEnvelope:
    """The motion envelope of ``--specific-force``, ``--omega-max``, ``--angular-accel``."""
    return MotionEnvelope(value(args, "specific_force"), value(args, "omega_max"),
                          value(args, "angular_accel"))


def add_convention(parser, default=DEFAULT_CONVENTION):
    """``--convention paper|exact``."""
    parser.add_argument("--convention", choices=sorted(CONVENTIONS), default=default,
                        help="rate-error coefficient: paper (3/2, as printed) or exact "
                             f"(3/4, derived from estimator (2)); default {DEFAULT_CONVENTION}")


def add_relative_error(parser):
    """``--relative-error``, the r of (5)."""
    field_option(parser, "relative_error", default=str(DEFAULT_RELATIVE_ERROR))


REQUEST_DEFAULT = (f"default {DEFAULT_BOUND}, the certified sheet ({PAPER_BOUND} in sweep, "
                   "and with --combination rss or a lever-arm range, where the joint grade "
                   "is not defined)")


def add_bound(parser, default=None):
    """``--bound``, the installation-bound grade; ``default`` None for a request's (the grade
    is :func:`~gfimu_design.physics.grades.default_bound` of its combination)."""
    grades = "; ".join(f"{name}: {grade.label}" for name, grade in GRADES.items())
    parser.add_argument("--bound", choices=BOUNDS, default=default,
                        help=(f"installation bound grade ({grades}; joint takes about "
                             f"{JOINT_DEFAULT_SECONDS} s on the built-in design, yield about "
                             f"{YIELD_DEFAULT_SECONDS:g} s, measured); "
                             + (f"default {default}" if default else REQUEST_DEFAULT)
                        ).replace("%", "%%"))  # argparse formats it


def add_array(parser):
    """``--layout NAME`` or ``--array FILE``."""
    group = parser.add_mutually_exclusive_group("--layout")
    group.add_argument("--layout", choices=tuple(LAYOUTS), default=None,
                       help="a built-in accelerometer layout (default six, Fig. 2)")
    group.add_argument("--array", metavar="FILE", default=None,
                       help="an array from a TOML or CSV file (gfimu_design/io/array_files.py)")


def add_housing(parser):
    """``--housing``: the lever arm as the largest at which the layout fits a housing."""
    parser.add_argument("--housing", metavar="'Q cube'|'Q sphere'|'A x B x C box'", default=None,
                        help="instead of --lever-arm: the largest lever arm at which the layout's "
                             "accelerometers fit a cube of this edge, a sphere of this radius "
                             "or a box of these edges along x, y, z, centred on O, e.g. '60 mm "
                             "cube', '30 mm sphere', '60 x 40 x 30 mm box'")


def add_executor(parser, study: bool = False):
    """``--executor``, ``--scheduler``, ``--workers``: where chunks of work run."""
    parser.add_argument("--executor", choices=EXECUTORS, default=None,
                        help="where chunks run: local processes (every core) or a Dask "
                             "cluster; default: " + ("the study's" if study else "local"))
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="dask: the scheduler of a running cluster (tcp://host:8786); "
                             "without it a LocalCluster is started")
    parser.add_argument("--workers", type=int, default=None,
                        help="local processes or LocalCluster workers (default: every core)")


def executor(args):
    """The executor the options name (a context manager)."""
    from ..execution.executors import executor as make

    return make(args.executor or "local", args.scheduler, args.workers)


def whole_number(least: int):
    """An argparse type: an integer of at least ``least`` (argparse names the option and
    exits 2 on anything else: an option that could do nothing, such as zero evaluations, is
    refused)."""
    def parse(text: str) -> int:
        import argparse

        try:
            value = int(text)
        except ValueError:
            value = least - 1
        if value < least:
            raise argparse.ArgumentTypeError(f"expected an integer >= {least}, got {text!r}")
        return value
    return parse


def refuse_unused(args, names, why: str) -> None:
    """InputError for the first of the options ``names`` that was given, which does nothing
    ``why`` (an option that does nothing is refused, not ignored)."""
    for name in names:
        if getattr(args, name, None) not in (None, False):
            raise InputError(name, f"no {option_name(name)} {why}", getattr(args, name),
                             option_name(name))
