"""Errors a user can act on, grouped by the phase they happen in (as ASE's calculators do).

The CLI turns each into one line on stderr and a non-zero exit code; no traceback.
"""

from __future__ import annotations


class SltError(Exception):
    """Base of every error meant for the user: ``str(err)`` is the one line we print."""

    exit_code = 1


class InputError(SltError):
    """Bad user input: YAML, units, out-of-range values, unknown options."""

    exit_code = 2


class SetupError(SltError):
    """The environment is not ready: YADE missing, template missing, folder not writable."""

    exit_code = 3


class RunError(SltError):
    """A simulation failed, diverged or timed out."""

    exit_code = 4


class ParseError(SltError):
    """A result file could not be read or lacks what is needed."""

    exit_code = 5


class TableError(SltError):
    """A lookup outside a table's range, or a missing coefficient."""

    exit_code = 2


class Interrupted(SltError):
    """Ctrl-C or SIGTERM stopped the command; ``str(err)`` says what was kept and how to resume."""

    exit_code = 130  # 128 + SIGINT, as a shell reports an interrupted command
