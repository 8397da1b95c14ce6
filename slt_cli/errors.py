"""Errors a user can act on, grouped by the phase they happen in (as ASE's calculators do).

The CLI turns each into one line on stderr and a non-zero exit code; no traceback.  Each phase
names its exit code in its class line (README: exit codes).
"""

from __future__ import annotations


class SltError(Exception):
    """Base of every error meant for the user: ``str(err)`` is the one line we print."""

    exit_code = 1

    def __init_subclass__(cls, exit_code: int | None = None, **kw):
        super().__init_subclass__(**kw)
        if exit_code is not None:
            cls.exit_code = exit_code


class InputError(SltError, exit_code=2):
    """Bad user input: YAML, units, out-of-range values, unknown options."""


class SetupError(SltError, exit_code=3):
    """The environment is not ready: YADE missing, template missing, folder not writable."""


class RunError(SltError, exit_code=4):
    """A simulation failed, diverged or timed out."""


class ParseError(SltError, exit_code=5):
    """A result file could not be read or lacks what is needed."""


class TableError(SltError, exit_code=2):
    """A lookup outside a table's range, or a missing coefficient."""


class Interrupted(SltError, exit_code=130):  # 128 + SIGINT, as a shell reports an interrupted command
    """Ctrl-C or SIGTERM stopped the command; ``str(err)`` says what was kept and how to resume."""
