"""Options shared by several subcommands (as rasterio's ``rio`` keeps them), so that
``--profile``, ``--seed``, ``--out``, ``--timeout``, ``--workers`` and ``--json`` mean the
same thing, with the same types and defaults, wherever they appear."""

from __future__ import annotations

from pathlib import Path

import click

from .engine.executor import DEFAULT_WORKERS
from .engine.kinds import KINDS, PROFILES
from .paths import DEFAULT_OUT


def profile_option(default: str | None = "fast",
                   help: str = "Specimen size of every run: smoke (seconds), fast, paper (the paper's sizes)."):
    return click.option("--profile", type=click.Choice(PROFILES), default=default,
                        show_default=default is not None, help=help)


def seed_option(default: int | None = 1, help: str = "Packing seed."):
    return click.option("--seed", type=click.IntRange(0), default=default,
                        show_default=default is not None, help=help)


def out_option(help: str = "Output folder: runs and packings in it are reused, never recomputed."):
    return click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
                        default=DEFAULT_OUT, show_default=True, help=help)


timeout_option = click.option(
    "--timeout", type=click.FloatRange(min=0, min_open=True), default=None,
    help="Seconds per run before it is killed (recorded as timeout, retried on the next call).")

workers_option = click.option(
    "--workers", type=click.IntRange(1), default=DEFAULT_WORKERS, show_default=True,
    help="YADE runs at the same time (one thread each).")


def kinds_of(ctx: click.Context):
    """The registry of test kinds the commands hand the runner: ``KINDS``, or the one a caller put in
    the Click context object (``cli.main(args, obj={"kinds": ...})``; the tests' fixture kinds)."""
    obj = ctx.find_root().obj
    return obj.get("kinds", KINDS) if isinstance(obj, dict) else KINDS


def json_option(help: str = "Print JSON (SI units) instead of text."):
    return click.option("--json", "as_json", is_flag=True, help=help)


def ensure_folder(path: Path, option: str) -> Path:
    """Create the folder an option names and make sure a file can be written in it, or raise
    one SetupError naming the option and the path (under /proc, under a file, read-only)."""
    import tempfile

    from .errors import SetupError

    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".slt-write-test-"):
            pass
    except OSError as err:
        why = err.strerror or type(err).__name__
        raise SetupError(f"{option} {path}: cannot create or write the folder ({why})") from None
    return path
