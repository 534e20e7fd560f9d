"""The package's exceptions and the exit statuses of the CLI.

::

    GfimuError                      base of everything the package raises on purpose
    ├── InputError (ValueError)     a value, unit, option or file that is not acceptable
    │   └── OutputError             an output that cannot be written where asked (a
    │                               read-only folder, a full disk): exit status 6
    └── ExecutorError (RuntimeError)  the cluster a run asked for could not be started (a
                                    LocalCluster whose workers did not come up): exit 7

Every message names the field (the Python parameter; the CLI prints the matching option,
``lever_arm`` -> ``--lever-arm``, or the file, line and key it came from) and says what was
expected. An infeasible design is not an error: it is a result with a status and a reason.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_INFEASIBLE = 3
EXIT_SOLVER_FAILED = 4
EXIT_VERIFY_FAILED = 5
EXIT_OUTPUT_FAILED = 6
EXIT_EXECUTOR_FAILED = 7
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report a command ended by Ctrl-C
EXIT_TERMINATED = 143  # 128 + SIGTERM
EXCERPT = 120  # characters of a bad value quoted in a message, at most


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
    where
        Where the value came from, if not the parameter itself (``"--lever-arm"``,
        ``"study.toml:4: design.lever_arm"``); the message names it instead of ``field``.
    note
        What is wrong with ``got``, after it (``"a file gfimu-design did not write"``): never
        cut, where a long value is cut to its first :data:`EXCERPT` characters.
    """

    exit_status = EXIT_BAD_INPUT

    def __init__(self, field: str, expected: str, got: object = None, where: str | None = None,
                 note: str | None = None):
        self.field = field
        self.expected = expected
        self.got = got
        self.where = where
        self.note = note
        super().__init__(self.describe(where or field))

    def describe(self, name: str) -> str:
        """The message, with the field called ``name``."""
        text = f"{name}: expected {self.expected}"
        if self.got is not None:
            got = repr(self.got) if isinstance(self.got, str) else str(self.got)
            text += ", got " + (got if len(got) <= EXCERPT else got[:EXCERPT - 1] + "…")
        if self.note:
            text += f" ({self.note})"
        return text

    def at(self, where: str) -> InputError:
        """The same error, located at ``where``."""
        return type(self)(self.field, self.expected, self.got, where, self.note)

    def __reduce__(self):
        """Pickled with its fields, so that it survives a process boundary (a worker's error
        reaches the parent as itself)."""
        return type(self), (self.field, self.expected, self.got, self.where, self.note)


class OutputError(InputError):
    """An output could not be written where asked: the folder is read-only, the disk full.
    Nothing half-written is left, and a previous output stays as it was."""

    exit_status = EXIT_OUTPUT_FAILED


class ExecutorError(GfimuError, RuntimeError):
    """The executor a run asked for could not be started (a Dask LocalCluster whose workers
    did not come up in time, on a machine too loaded or too restricted for them): not a bug
    and not bad input. Nothing was computed or written; the run may be tried again, or run
    with the local executor."""

    exit_status = EXIT_EXECUTOR_FAILED
