"""What the terminal shows is one line per message and never runs anything (issue 37): a
library's warning is held, not printed; a message that holds a line break (a parser's own
words) is one line; a control character or a bidirectional override from a user's file (a
part named ``\\x1b[2J…``) is shown as its escape, on stderr and in the tables on stdout."""

from __future__ import annotations

import warnings

import pytest

import gfimu_design.cli as cli
from gfimu_design.cli import main
from gfimu_design.cli.output import Output, one_line, render
from gfimu_design.errors import InputError


@pytest.mark.parametrize("text, shown", [
    ("a\nb", "a b"), ("a \r\n  b", "a b"), ("a\tb", "a b"), ("a\u2028b", "a b"),
    ("\x1b[2Jcleared", "\\x1b[2Jcleared"), ("evil\u202etxt", "evil\\u202etxt"),
    ("bell\x07", "bell\\x07"), ("del\x7f", "del\\x7f"), ("c1\x9b", "c1\\x9b"),
    ("café 名前 µg/√Hz ±", "café 名前 µg/√Hz ±"),  # text as it is
])
def test_one_line_breaks_and_escapes_what_a_terminal_would_act_on(text, shown):
    assert one_line(text) == shown


def _command_that(monkeypatch, act):
    """``requirements`` whose work is ``act()`` (the parser and the printing are the CLI's)."""
    def watched(args):
        return act()

    monkeypatch.setattr(cli, "_watched", watched)


def _command_that_warns(monkeypatch, message: str, category) -> None:
    """``requirements`` whose work warns ``message`` (a library's warning) and ends well."""
    def act():
        warnings.warn(message, category, stacklevel=1)
        return Output({"part": "x"})

    _command_that(monkeypatch, act)
    monkeypatch.delenv(cli.TRACEBACK_VARIABLE, raising=False)


@pytest.mark.filterwarnings("default")  # Python's own default, as a user's run has it
def test_a_library_warning_is_held_off_stderr(monkeypatch, capsys):
    _command_that_warns(monkeypatch, "overflow encountered in multiply", RuntimeWarning)
    assert main(["requirements"]) == 0
    assert capsys.readouterr().err == ""
    monkeypatch.setenv(cli.TRACEBACK_VARIABLE, "1")  # the developer's switch shows it
    assert main(["requirements"]) == 0
    assert "RuntimeWarning: overflow encountered" in capsys.readouterr().err


def test_a_warning_the_filters_make_an_error_still_raises(monkeypatch, capsys):
    """The suite runs with warnings as errors (pyproject.toml): holding them in the CLI must
    not hide one from the tests."""
    _command_that_warns(monkeypatch, "a library's warning", UserWarning)
    assert main(["requirements"]) == 1
    assert "UserWarning: a library's warning" in capsys.readouterr().err


@pytest.mark.parametrize("error", [
    InputError("log", "a CSV file", where="b.csv",
               note="Error tokenizing data. C error: Expected 1 fields in line 3, saw 2\n"),
    InputError("name", "a name", "two\nlines\x1b[2J", "--name"),
    RuntimeError("an internal error\nwith a second line"),
])
def test_every_message_is_one_line_whatever_it_holds(monkeypatch, capsys, error):
    def act():
        raise error

    _command_that(monkeypatch, act)
    monkeypatch.delenv(cli.TRACEBACK_VARIABLE, raising=False)
    assert main(["requirements"]) in (1, 2)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gfimu-design: ") and "\x1b" not in err


def test_a_name_from_a_file_is_escaped_in_a_table_not_in_json():
    """A part's name as a catalogue gave it: the table people read shows its escapes, the
    JSON tools read keeps it as it is."""
    name = "\x1b[31mred\u202eevil\nsecond line"
    output = Output({"part": name}, rows=[{"part": name}], rows_name="parts",
                    row_keys=["part"], detail=("the part", [{"part": name}], ["part"]))
    table = render("parts", output, "table")
    assert "\x1b" not in table and "\u202e" not in table and "\nsecond line" not in table
    assert "\\x1b[31mred\\u202eevil second line" in table
    assert '"part": "\\u001b[31mred\\u202eevil\\nsecond line"' in render("parts", output, "json")
