"""Every ``--help`` shows each option's default, the units a quantity takes, and one example
that parses (issue 12, item 6)."""

from __future__ import annotations

import argparse
import re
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
        if not action.option_strings or action.nargs == 0 or action.help == argparse.SUPPRESS:
            continue  # a hidden option is refused, not offered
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


@pytest.mark.parametrize("name", ["requirements", "choose", "parts", "optimise-layout",
                                  "sweep", "verify"])
def test_options_are_grouped_envelope_design_grade_output(name, capsys):
    """Issue 39 item 6: each option of OPTION_GROUPS under its group's title; what is left
    under "options" is the command's own (at most 8 of them)."""
    from gfimu_design.cli.options import OPTION_GROUPS

    assert main([name, "--help"]) == 0
    printed = capsys.readouterr().out
    sections = {}
    for block in printed.split("\n\n"):
        title, _, body = block.partition(":\n")
        sections[title.strip().splitlines()[-1]] = re.findall(r"^  (--[a-z-]+)", body, re.M)
    actions = _subparser(name)._option_string_actions
    for title, options in OPTION_GROUPS.items():
        listed = [o for o in actions if o in options and actions[o].help != argparse.SUPPRESS]
        if listed:
            assert set(listed) == set(sections[title]), title
    assert len(sections["options"]) <= 8, sections["options"]


def test_init_writes_the_envelope_once_and_every_command_reads_it(tmp_path, capsys):
    """``init`` writes what was typed (and the defaults) to a config file that requirements
    reads to the same sheet as the options themselves; it never replaces a file, and a bad
    value writes nothing."""
    import json

    config = tmp_path / "unit.toml"
    envelope = ["--omega-min", "2 rev/s", "--rate-error", "10 deg/s", "--specific-force", "2 g"]
    assert main(["init", str(config), *envelope]) == 0
    assert 'rate_error = "10 deg/s"' in config.read_text("utf-8")
    capsys.readouterr()
    sheets = []
    for argv in (["--config", str(config)], envelope):
        assert main(["requirements", "--bound", "paper", *argv, "--format", "json"]) == 0
        sheets.append(json.loads(capsys.readouterr().out)["sheet"])
    assert sheets[0] == sheets[1]
    config.write_text("# mine\n", encoding="utf-8")
    assert main(["init", str(config)]) == 2
    assert config.read_text("utf-8") == "# mine\n"  # a file there is the user's: left whole
    assert main(["init", str(tmp_path / "new.toml"), "--omega-min", "2 kg"]) == 2
    assert "--omega-min" in capsys.readouterr().err and not (tmp_path / "new.toml").exists()


def test_choose_offers_no_grade_it_does_not_certify_in(capsys):
    """Issue 37: choose certifies every candidate in the joint grade, so --help offers no
    --bound, yield or combination option (given, they are refused with what to do instead:
    tests/cli/test_yield_cli.py)."""
    assert main(["choose", "--help"]) == 0
    printed = capsys.readouterr().out
    for option in ("--bound", "--yield", "--yield-model", "--combination", "--method"):
        assert not re.search(rf"{option}\b(?!-)", printed), option
