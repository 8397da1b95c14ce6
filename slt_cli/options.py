"""Options shared by several subcommands (as rasterio's ``rio`` keeps them), so that
``--profile``, ``--seed``, ``--out``, ``--timeout``, ``--workers``, ``--executor`` and
``--json`` mean the same thing, with the same types and defaults, wherever they appear."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import click

from .engine.executor import DEFAULT_WORKERS
from .engine.kinds import PROFILES
from .engine.scenes import SCENES
from .paths import DEFAULT_OUT


def profile_option(default: str | None = "fast",
                   help: str = "Specimen size of every run: smoke (seconds), fast, paper (the paper's sizes)."):
    return click.option("--profile", type=click.Choice(PROFILES), default=default,
                        show_default=default is not None, help=help)


def seed_option(default: int | None = 1, help: str = "Packing seed."):
    from .engine.scenes import SEED_MAX

    return click.option("--seed", type=click.IntRange(0, SEED_MAX), default=default,
                        show_default=default is not None, help=help)


def out_option(help: str = "Output folder: runs and packings in it are reused, never recomputed."):
    return click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path),
                        default=DEFAULT_OUT, show_default=True, help=help)


def _finite_timeout(ctx, param, value):
    # FloatRange lets nan through (every comparison with it is false), and nan then meant no limit
    if value is not None and not math.isfinite(value):
        raise click.BadParameter(f"must be a finite number of seconds > 0, got {value!r}")
    return value


timeout_option = click.option(
    "--timeout", type=click.FloatRange(min=0, min_open=True), default=None, callback=_finite_timeout,
    help="Seconds per run before it is killed (recorded as timeout, retried on the next call).")

workers_option = click.option(
    "--workers", type=click.IntRange(1), default=DEFAULT_WORKERS, show_default=True,
    help="YADE runs at the same time (one thread each).")


def kinds_of(ctx: click.Context):
    """The registry of test kinds the commands hand the runner: ``SCENES``, or the one a caller put in
    the Click context object (``cli.main(args, obj={"kinds": ...})``; the tests' fixture kinds)."""
    obj = ctx.find_root().obj
    return obj.get("kinds", SCENES) if isinstance(obj, dict) else SCENES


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


SCHEDULER_ENV = "SLT_DASK_SCHEDULER"
SCHEDULER_OPTION = "scheduler"


def executor_options(f):
    """``--executor local|dask``, ``--scheduler ADDRESS`` (or $SLT_DASK_SCHEDULER) and
    ``--dashboard``, handed to the command as one ``executor`` argument (an ExecutorChoice;
    ``executor.make(workers)`` builds it).  docs/cluster.md."""
    from .engine.executor import EXECUTORS, ExecutorChoice

    @functools.wraps(f)
    def wrapper(*args, executor, scheduler, dashboard, **kwargs):
        if executor != "dask" and dashboard:
            raise click.UsageError("--dashboard needs --executor dask")
        if executor != "dask" and scheduler and _given(SCHEDULER_OPTION):
            raise click.UsageError("--scheduler needs --executor dask")
        choice = ExecutorChoice(executor, scheduler if executor == "dask" else None, dashboard)
        return f(*args, executor=choice, **kwargs)

    options = [
        click.option("--executor", type=click.Choice(EXECUTORS), default="local", show_default=True,
                     help="Where runs execute: a pool on this machine, or Dask (a LocalCluster of "
                          "--workers processes on 127.0.0.1, or the cluster of --scheduler)."),
        click.option("--scheduler", SCHEDULER_OPTION, metavar="ADDRESS", envvar=SCHEDULER_ENV,
                     default=None, help="With --executor dask: join the Dask cluster whose scheduler is "
                                        f"at ADDRESS, e.g. tcp://10.0.0.5:8786 [env {SCHEDULER_ENV}]; "
                                        "the run folder must be shared with its workers."),
        click.option("--dashboard", is_flag=True,
                     help="With --executor dask and no --scheduler: serve Dask's dashboard on "
                          "127.0.0.1 (needs bokeh)."),
    ]
    for option in reversed(options):
        wrapper = option(wrapper)
    return wrapper


def _given(name: str) -> bool:
    """True if the option was on the command line (not from its environment variable)."""
    ctx = click.get_current_context()
    return ctx.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE
