"""Where runs execute: executors in the concurrent.futures style, and the plan loop.

Anything with ``submit(fn, *args, **kwargs) -> Future``, ``map`` and ``shutdown`` (a
``concurrent.futures.Executor``) can run a plan: the local pool of worker threads
(the work itself is a subprocess, so threads do not fight over the GIL), a
synchronous executor for tests, or a Dask cluster (``dask_executor.DaskExecutor``, on
``Client.get_executor()``), since ``runner.run_one`` is a module-level function of picklable
arguments and returns a picklable dataclass.  See docs/runner.md and docs/cluster.md.
"""

from __future__ import annotations

import errno
import threading
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from . import runner
from ..errors import SetupError
from .profile import YadeProfile
from .scenes import SCENES

DEFAULT_WORKERS = 2  # the machine's cores; each YADE run is pinned to one thread


class LocalExecutor(Executor):
    """N worker threads on this machine, each waiting on one YADE subprocess at a time."""

    def __init__(self, workers: int = DEFAULT_WORKERS):
        if workers < 1:
            raise ValueError("workers must be >= 1")
        self.workers = workers
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="slt-worker")

    def submit(self, fn, /, *args, **kwargs) -> Future:
        return self._pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


class SyncExecutor(Executor):
    """Runs each call at submit time in the caller's thread (signac-flow's fake scheduler):
    deterministic order, exceptions land in the Future, Ctrl-C propagates."""

    workers = 1

    def __init__(self):
        self._shutdown = False
        self.calls: list[tuple] = []  # (fn name, args) in submission order, for tests

    def submit(self, fn, /, *args, **kwargs) -> Future:
        if self._shutdown:
            raise RuntimeError("cannot submit after shutdown")
        self.calls.append((getattr(fn, "__name__", repr(fn)), args))
        future: Future = Future()
        future.set_running_or_notify_cancel()
        try:
            result = fn(*args, **kwargs)
        except (KeyboardInterrupt, SystemExit):
            raise
        except BaseException as err:  # noqa: BLE001 - delivered through the Future
            future.set_exception(err)
        else:
            future.set_result(result)
        return future

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._shutdown = True


FakeScheduler = SyncExecutor

WAKE_S = 0.5  # the main thread's longest sleep while runs go on


def _completed(futures):
    """The futures as they finish (like as_completed), the waiting thread waking every WAKE_S, so it
    checks for a Ctrl-C at least that often (a guard: one foreground run of the interrupt test hung
    until its fake runs ended, cause not found; Linux normally wakes the main thread itself)."""
    pending = set(futures)
    while pending:
        done, pending = wait(pending, timeout=WAKE_S, return_when=FIRST_COMPLETED)
        yield from done


EXECUTORS = ("local", "dask")


@dataclass(frozen=True)
class ExecutorChoice:
    """Which executor a command runs on (``--executor``, ``--scheduler``, ``--dashboard``)."""

    kind: str = "local"
    scheduler: str | None = None  # a Dask scheduler's address: join its cluster
    dashboard: bool = False       # the LocalCluster's dashboard, on 127.0.0.1

    def make(self, workers: int = DEFAULT_WORKERS) -> Executor:
        return make_executor(workers, self)


def make_executor(workers: int = DEFAULT_WORKERS, choice: ExecutorChoice | None = None) -> Executor:
    """The local pool, or a Dask cluster (a LocalCluster of ``workers``, or ``choice.scheduler``'s)."""
    choice = choice or ExecutorChoice()
    if choice.kind == "local":
        return LocalExecutor(workers)
    if choice.kind != "dask":
        raise SetupError(f"--executor {choice.kind}: unknown; choose one of {', '.join(EXECUTORS)}")
    try:
        from .dask_executor import DaskExecutor
    except ImportError as err:
        raise SetupError(f"--executor dask needs Dask's distributed ({err}); "
                         "install it with `make setup` (pip install -e '.[cluster]')") from err
    return DaskExecutor(workers, scheduler=choice.scheduler, dashboard=choice.dashboard)


def check_yade(profile: YadeProfile, executor: Executor) -> None:
    """YADE must work where the runs run: here, or on a worker of a cluster slt joined."""
    check = getattr(executor, "check_yade", None)
    if check is not None:
        check(profile)
    else:
        profile.check()


def describe(executor: Executor) -> str:
    describe_ = getattr(executor, "describe", None)
    return describe_() if describe_ is not None else f"{getattr(executor, 'workers', '?')} workers"


# -- the plan loop ---------------------------------------------------------------------------
@dataclass
class Outcome:
    """One planned run and how it ended."""

    plan: str
    spec: dict
    result: runner.RunResult


def _error_result(spec: dict, err: Exception, out_dir: Path, planned=None) -> runner.RunResult:
    # A setup problem in one run (e.g. a template missing for a kind) is that run's failure,
    # recorded and retried next time; it does not stop the others.
    key = planned.key if planned is not None else "?"  # "?": the run could not even be planned
    folder = planned.folder(out_dir) if planned is not None else Path(out_dir) / "?"
    return runner.RunResult(key=key, kind=str(spec.get("kind", "?")), status="crashed",
                            reason=f"{type(err).__name__}: {err}",
                            path=planned.result_path(out_dir) if planned is not None else folder,
                            wall_time=0.0, cached=False, log=folder / runner.LOG, spec=spec)


# Errors of the output folder's disk, not of one run: every later run would fail alike.
DISK_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EROFS)


def _disk_full(err: BaseException | None) -> bool:
    return isinstance(err, (OSError, SetupError)) and getattr(err, "errno", None) in DISK_ERRNOS


def _plan(spec, template_root, kinds) -> runner.Planned | None:
    try:
        return runner.plan_run(spec, template_root, kinds)
    except SetupError:
        return None


def execute(items: Iterable[tuple[str, dict]], out_dir, executor: Executor, *,
            profile: YadeProfile | None = None, timeout: float | None = None, retries: int = 0,
            template_root=None, on_result: Callable[[Outcome], None] | None = None,
            on_packing: Callable[[runner.RunResult | None], None] | None = None,
            kinds=SCENES) -> list[Outcome]:
    """Run every (plan, spec) not finished yet; one failure never stops the others.  A spec may be a
    ``runner.Planned`` already (run-plan plans its runs for the dry-run table and hands them on).

    Distinct packings are submitted first, so the workers build them in parallel instead of
    one worker waiting on another's packing lock.  On KeyboardInterrupt (Ctrl-C, or SIGTERM
    turned into it by the caller) every running YADE process group is killed, queued runs are
    cancelled, and the interrupt propagates: finished results stay, nothing partial remains.
    """
    items = list(items)
    out_dir = Path(out_dir)
    profile = profile or YadeProfile.load()
    kw = dict(profile=profile, timeout=timeout, template_root=template_root, retries=retries, kinds=kinds)
    outcomes: list[Outcome] = []
    lock = threading.Lock()
    runner.reset_stop()  # a previous, interrupted plan in this process must not block this one
    try:
        planned = [_plan(spec, template_root, kinds) for _, spec in items]  # each run planned once
        packings = {p.packing.key: p for p in planned
                    if p is not None and p.packing is not None and not runner.is_done(p.packing, out_dir)}
        pack_futures = [executor.submit(runner.ensure_packing, p, out_dir, **kw) for p in packings.values()]
        # a run that could not be planned runs from its spec: its setup error becomes its failure
        futures = {executor.submit(runner.run_one, p if p is not None else spec, out_dir, **kw):
                   (plan, getattr(spec, "spec", spec), p)
                   for (plan, spec), p in zip(items, planned)}
        for fut in _completed(pack_futures):
            if on_packing is not None and fut.exception() is None:
                on_packing(fut.result())
        for fut in _completed(futures):
            plan, spec, p = futures[fut]
            err = fut.exception()
            if isinstance(err, runner.RunInterrupted):
                continue
            if _disk_full(err):
                why = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
                raise SetupError(f"{why}: the output folder {out_dir} cannot take more files; the "
                                 f"{sum(o.result.finished for o in outcomes)} runs finished before are "
                                 "kept, nothing partial; free space and rerun the same command")
            result = _error_result(spec, err, out_dir, p) if err is not None else fut.result()
            outcome = Outcome(plan=plan, spec=spec, result=result)
            with lock:
                outcomes.append(outcome)
            if on_result is not None:
                on_result(outcome)
    except BaseException:
        runner.stop_all()
        executor.shutdown(wait=True, cancel_futures=True)
        raise
    return outcomes
