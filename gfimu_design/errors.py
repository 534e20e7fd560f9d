"""The package's exceptions and the exit statuses the CLI maps them to.

::

    GfimuError                      base of everything the package raises on purpose
    └── InputError (ValueError)     a value, unit or option that is not acceptable   exit 2

Every message names the field (the Python parameter; the CLI prints the matching option,
``lever_arm`` -> ``--lever-arm``) and says what was expected.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2


class GfimuError(Exception):
    """Base class of the errors gfimu_design raises deliberately."""

    exit_status = EXIT_INTERNAL


class InputError(GfimuError, ValueError):
    """An input value is non-physical, of the wrong unit, or malformed.

    Parameters
    ----------
    field
        The parameter's Python name, e.g. ``"lever_arm"``.
    expected
        What would have been acceptable, e.g. ``"a positive finite length"``.
    got
        What was given, as the user wrote it (optional).
    """

    exit_status = EXIT_BAD_INPUT

    def __init__(self, field: str, expected: str, got: object = None):
        self.field = field
        self.expected = expected
        self.got = got
        super().__init__(self.describe(field))

    def describe(self, name: str) -> str:
        """The message, with the field called ``name`` (the CLI passes its option name)."""
        text = f"{name}: expected {self.expected}"
        if self.got is not None:
            text += f", got {self.got!r}" if isinstance(self.got, str) else f", got {self.got}"
        return text
