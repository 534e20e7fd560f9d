"""The ``gfimu-design`` command line: thin subcommands over the Python API.

Exit statuses:

== =====================================================================================
0  done
1  an internal error (a bug: please report it)
2  bad input: a value, unit, option or file (one line on stderr naming it; nothing written)
3  infeasible in the grade asked for (default ``joint``): ``requirements``, ``parts`` (the
   point) or ``sweep``, ``run`` (any point or row); the result, its reason or count printed,
   the table or report written whole
4  ``requirements``, ``parts``: the solver failed (status printed; values not to be trusted)
5  ``verify``: a worst-case budget was exceeded by a simulated sample (rows printed)
6  an output could not be written (read-only folder, full disk); the previous one is whole
7  the executor asked for could not start (a Dask LocalCluster whose workers did not come
   up): nothing computed or written; try again or use ``--executor local``
130 interrupted (Ctrl-C): workers ended, temporary files removed, the previous output whole
143 terminated (SIGTERM): as for 130
== =====================================================================================

Every quantity accepts units (``"10 mm"``, ``"5 rev/s"``, ``"0.1 mg"``); a bare number is SI.
``--format json`` prints one JSON object of SI values whose keys carry their unit (see
:mod:`gfimu_design.io.columns`); ``csv`` the same as rows; ``table`` (default) is for people.

One module per command group (``cmd_init``, ``cmd_run``, ``cmd_verify``, ``cmd_array``,
``cmd_requirements``, ``cmd_parts``, ``cmd_choose``, ``cmd_layout``, ``cmd_characterize``,
``cmd_calibrate``, ``cmd_rates``, ``cmd_accept``, ``cmd_plan``,
``cmd_relations``), each a tuple ``COMMANDS`` of
:class:`~.options.Command`; options shared by several in :mod:`.options` and
:mod:`.request_options`; all rendering in :mod:`.output`. Heavy modules (pandas, cvxpy)
load only in the commands that need them.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import warnings

from ..errors import (
    EXIT_BAD_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_TERMINATED,
    GfimuError,
    InputError,
)
from ..version import __version__
from . import (
    cmd_accept,
    cmd_array,
    cmd_calibrate,
    cmd_characterize,
    cmd_choose,
    cmd_init,
    cmd_layout,
    cmd_parts,
    cmd_plan,
    cmd_rates,
    cmd_relations,
    cmd_requirements,
    cmd_run,
    cmd_verify,
)
from .options import GroupedParser, option_name
from .output import PROG, one_line, render, say
from .progress import SearchProgress

COMMANDS = (*cmd_init.COMMANDS, *cmd_run.COMMANDS, *cmd_verify.COMMANDS, *cmd_array.COMMANDS,
            *cmd_requirements.COMMANDS, *cmd_parts.COMMANDS, *cmd_choose.COMMANDS,
            *cmd_layout.COMMANDS,
            *cmd_characterize.COMMANDS, *cmd_calibrate.COMMANDS, *cmd_rates.COMMANDS,
            *cmd_accept.COMMANDS, *cmd_plan.COMMANDS,
            *cmd_relations.COMMANDS)
TRACEBACK_VARIABLE = "GFIMU_TRACEBACK"


class _Parser(argparse.ArgumentParser):
    """argparse, with usage errors as one line and exit status 2."""

    def error(self, message):
        self.exit(2, one_line(f"{PROG}: error: {message}{_did_you_mean(self, message)}") + "\n")


def _option_strings(parser: argparse.ArgumentParser) -> list[str]:
    """Every option string of ``parser`` and of its subcommands."""
    found = list(parser._option_string_actions)
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                found += _option_strings(sub)
    return found


def _did_you_mean(parser: argparse.ArgumentParser, message: str) -> str:
    """"; did you mean …?" for a mistyped choice (a layout, a grade) or option, else ""."""
    import difflib
    import re

    choice = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
    if choice:
        typed, known = choice.group(1), re.findall(r"'([^']*)'", choice.group(2))
    else:
        unknown = re.search(r"unrecognized arguments: (.*)", message)
        words = [w.split("=")[0] for w in (unknown.group(1).split() if unknown else [])
                 if w.startswith("--")]
        if not words:
            return ""
        typed = words[0]  # an option of another command is not what was meant here
        known = [option for option in _option_strings(parser) if option != typed]
    close = difflib.get_close_matches(typed, known, n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help that shows each option's default (where it has one its text does not already
    name) and keeps the example under it as written."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.option_strings and action.nargs != 0 and "default" not in text \
                and action.default not in (None, argparse.SUPPRESS):
            text += " (default: %(default)s)"
        return text


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser: one subcommand per entry of :data:`COMMANDS`, each with its
    options. Start-up builds only what it parses: given ``only``, the command being run,
    that subcommand alone; given "" (no command named: ``--help``, a typo), every
    subcommand's name and help but no options."""
    parser = _Parser(prog=PROG, allow_abbrev=False,
                     description="Requirements for gyro-free (accelerometer-only) inertial "
                                 "measurement units.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        if only not in (None, "", command.name):
            continue
        p = sub.add_parser(command.name, help=command.help, description=command.help,
                           allow_abbrev=False, formatter_class=_HelpFormatter,
                           epilog=f"example:\n  {PROG} {command.example}")
        if only in (None, command.name):
            grouped = GroupedParser(p)
            command.setup(grouped)
            grouped.add_argument("--format", choices=("table", "json", "csv"), default="table",
                                 help="output: table for people (default), json or csv for "
                                      "tools")
        p.set_defaults(action=command.action)
    return parser


def _command_of(argv: list[str]) -> str | None:
    """The command ``argv`` runs, if it names one (its first word that is not an option;
    None where the top-level help comes first: it lists every command)."""
    for word in argv:
        if word in ("-h", "--help"):
            return None
        if not word.startswith("-"):
            return word if word in {command.name for command in COMMANDS} else None
    return None


def _terminated(signum, frame):
    raise KeyboardInterrupt("SIGTERM")


def _watched(args):
    """The command's Output, its certified searches shown on a terminal (SearchProgress)."""
    from ..physics.search_watch import watched

    shown = SearchProgress(getattr(args, "format", "table"), args.command,
                           getattr(args, "quiet", False))
    try:
        with watched(shown):
            return args.action(args)
    finally:
        shown.close()


def _shown_names(parser: argparse.ArgumentParser) -> dict[str, str]:
    """What the user typed for each destination of ``parser`` and of its subcommands: the
    option (``--name``) or a positional's metavar (``LOG.csv``)."""
    names: dict[str, str] = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                names.update(_shown_names(sub))
        else:
            names[action.dest] = (action.option_strings[-1] if action.option_strings
                                  else str(action.metavar or action.dest))
    return names


def _not_utf8(parser: argparse.ArgumentParser, args) -> str | None:
    """The message for the first argument that is not UTF-8 text (the shell passed bytes
    that Python could only keep as surrogates: ``--name $'caf\\xe9'``, a file named on
    another system), naming its option or positional; None where every argument is text.
    Such a value is refused, not carried: a report, a workbook or a JSON could not hold it."""
    names = _shown_names(parser)
    for dest, value in vars(args).items():
        for item in value if isinstance(value, list) else [value]:
            if isinstance(item, str) and not _is_utf8(item):
                shown = item.encode("utf-8", "surrogateescape").decode("utf-8", "replace")
                return (f"{PROG}: error: {names.get(dest, dest)}: expected UTF-8 text, got "
                        f"{shown!r} (its bytes are not UTF-8: rename the file, or type the "
                        f"text again)")
    return None


def _is_utf8(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _parsed(argv: list[str]):
    """The parsed arguments, or the exit status where they end the run: a usage error,
    --help or --version, an argument that is not UTF-8 text, or Ctrl-C while they are
    read."""
    try:
        parser = build_parser(_command_of(argv) or "")  # "": none built
        args = parser.parse_args(argv)
    except SystemExit as done:  # usage error (2), or --help / --version (0)
        return done.code if isinstance(done.code, int) else EXIT_INTERNAL
    except KeyboardInterrupt:  # Ctrl-C while the command is being read: nothing begun
        say(f"{PROG}: interrupted")
        return EXIT_INTERRUPTED
    if (refused := _not_utf8(parser, args)) is not None:
        say(refused)
        return EXIT_BAD_INPUT
    return args


def main(argv=None) -> int:
    """Run the CLI; returns the exit status (see the module docstring)."""
    typed = sys.argv[1:] if argv is None else list(argv)
    args = _parsed(typed)
    if isinstance(args, int):
        return args
    args.typed = typed  # the command line as the user typed it, for reports' inputs
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminated)  # clean up as for Ctrl-C
    with warnings.catch_warnings(record=True) as held:
        status = _run(args)
    if os.environ.get(TRACEBACK_VARIABLE):
        for warning in held:
            print(warnings.formatwarning(warning.message, warning.category, warning.filename,
                                         warning.lineno), end="", file=sys.stderr)
    return status


def _run(args) -> int:
    """The command's exit status, its output printed and every message one line
    (:func:`.output.say`). A library's warning is recorded (main), not printed: under
    Python's default filters it is no news to the user, and where the filters make it an
    error (``-W error``, the test suite) it still raises."""
    try:
        output = _watched(args)
        print(render(args.command, output, args.format))
    except BrokenPipeError:  # the reader (e.g. `head`) went away: not an error of ours
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - keeps interpreter exit quiet
        return EXIT_OK
    except KeyboardInterrupt as stop:  # workers are ended, temporary files removed on the way
        say(f"{PROG}: {'terminated' if stop.args == ('SIGTERM',) else 'interrupted'}")
        return EXIT_TERMINATED if stop.args == ("SIGTERM",) else EXIT_INTERRUPTED
    except InputError as err:
        say(f"{PROG}: error: {err.describe(err.where or option_name(err.field))}")
        return err.exit_status
    except GfimuError as err:
        say(f"{PROG}: error: {err}")
        return err.exit_status
    except Exception as err:  # a bug: one line, the traceback only when asked for
        if os.environ.get(TRACEBACK_VARIABLE):
            raise
        say(f"{PROG}: internal error: {type(err).__name__}: {err} (a bug: please report it; "
            f"{TRACEBACK_VARIABLE}=1 shows where)")
        return EXIT_INTERNAL
    if output.message:
        say(f"{PROG}: {output.message}")
    return output.exit_status


if __name__ == "__main__":
    sys.exit(main())
