"""Every ``--help`` shows each option's default, the units a quantity takes, and one example
that parses (issue 12, item 6)."""

from __future__ import annotations

import argparse
import shlex

import pytest

from gfimu_design.cli import COMMANDS, build_parser, main
from gfimu_design.io.fields import FIELDS

NAMES = [command.name for command in COMMANDS]
QUICK = ("array", "example", "region", "budget", "installation")  # examples run in < 1 s


def _subparser(name: str) -> argparse.ArgumentParser:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


@pytest.mark.parametrize("name", NAMES)
def test_help_names_defaults_units_and_an_example(name, capsys):
    assert main([name, "--help"]) == 0
    printed = capsys.readouterr().out
    text = "".join(printed.split())  # unwrapped (argparse may break a line after a hyphen)
    command = next(c for c in COMMANDS if c.name == name)
    assert f"example:\n  gfimu-design {command.example}\n" in printed
    for action in _subparser(name)._actions:
        if not action.option_strings or action.nargs == 0:
            continue
        help_text = action.help.replace("%%", "%")  # as argparse prints it
        assert "".join(help_text.split()) in text, (name, action.dest)
        field = FIELDS.get(action.dest)
        if field is not None:
            assert field.kind.examples in help_text, (name, action.dest)
        if action.required:
            assert "(required)" in help_text, (name, action.dest)
        elif (field or action.choices) and "default" not in help_text:  # added by the formatter
            assert action.default is not None, (name, action.dest)
            assert "".join(f"{help_text} (default: {action.default})".split()) in text


@pytest.mark.parametrize("name", NAMES)
def test_every_example_parses(name):
    command = next(c for c in COMMANDS if c.name == name)
    words = shlex.split(command.example)
    assert words[0] == name
    args = build_parser().parse_args(words)
    assert args.command == name


@pytest.mark.parametrize("name", QUICK)
def test_quick_examples_run(name, capsys):
    command = next(c for c in COMMANDS if c.name == name)
    assert main(shlex.split(command.example)) == 0
    assert capsys.readouterr().out.strip()


def test_top_level_help_lists_every_command_whatever_follows(capsys):
    """Start-up builds only the command run, but the top-level help, even with a command
    after it, lists them all."""
    assert main(["--help", "region"]) == 0
    out = capsys.readouterr().out
    assert all(f"    {name}" in out for name in NAMES)


def test_bound_help_says_what_each_grade_is_and_how_long_joint_takes(capsys):
    """``--bound`` names each grade with what it is, and the joint grade's measured time."""
    import re

    from gfimu_design.physics.grades import GRADES, JOINT_DEFAULT_SECONDS

    assert main(["requirements", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for name, grade in GRADES.items():
        assert f"{name}: {grade.label}" in text
    assert re.search(rf"joint takes about {JOINT_DEFAULT_SECONDS} s", text)
