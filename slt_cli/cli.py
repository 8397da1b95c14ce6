"""The ``slt`` command: a Click group whose subcommands live in ``slt_cli.commands``.

Subcommands are imported lazily so that ``slt theory`` does not pay for h5py,
pandas or matplotlib.  Every :class:`~slt_cli.errors.SltError` becomes one line
on stderr and its exit code.  SIGTERM is turned into KeyboardInterrupt while a
command runs, so a kill stops runs as Ctrl-C does: the command says what was
kept (:class:`~slt_cli.errors.Interrupted`) and slt exits 130.
"""

from __future__ import annotations

import contextlib
import importlib
import signal
import sys
import threading

import click

from . import __version__
from .errors import Interrupted, SltError

# name -> "module:attribute"; each module holds one command.
COMMANDS = {
    "theory": "slt_cli.commands.theory:theory",
    "calibrate": "slt_cli.commands.calibrate:calibrate",
    "run": "slt_cli.commands.run:run",
    "run-plan": "slt_cli.commands.run_plan:run_plan",
    "fit": "slt_cli.commands.fit:fit",
    "compare": "slt_cli.commands.compare:compare",
    "doctor": "slt_cli.commands.doctor:doctor",
    "export": "slt_cli.commands.export:export",
}


class LazyGroup(click.Group):
    def list_commands(self, ctx):
        return sorted(COMMANDS)

    def get_command(self, ctx, name):
        target = COMMANDS.get(name)
        if target is None:
            return None
        module_name, attr = target.split(":")
        module = importlib.import_module(module_name)
        return getattr(module, attr)


INTERRUPTED = "finished results are kept; rerun the same command to resume"


def _raise_keyboard_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


@contextlib.contextmanager
def _sigterm_interrupts():
    """SIGTERM raises KeyboardInterrupt in the main thread while the block runs."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class SltGroup(LazyGroup):
    """Turns user-facing errors into one line and an exit code, and interrupts into exit 130."""

    def invoke(self, ctx):
        try:
            with _sigterm_interrupts():
                return super().invoke(ctx)
        except Interrupted as err:
            click.echo(f"slt: interrupted: {err}", err=True)
            ctx.exit(err.exit_code)
        except KeyboardInterrupt:
            click.echo(f"slt: interrupted: {INTERRUPTED}", err=True)
            ctx.exit(Interrupted.exit_code)
        except SltError as err:
            click.echo(f"slt: error: {err}", err=True)
            ctx.exit(err.exit_code)


@click.group(cls=SltGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="slt")
def cli():
    """Calibrate contact-bond micro-parameters of particle rock models (SLT method, YADE)."""


def main(argv=None, obj=None):
    try:
        cli.main(args=argv, prog_name="slt", standalone_mode=True, obj=obj)
    except KeyboardInterrupt:  # pragma: no cover - before or after a command ran
        click.echo(f"slt: interrupted: {INTERRUPTED}", err=True)
        sys.exit(Interrupted.exit_code)


if __name__ == "__main__":  # pragma: no cover
    main()
