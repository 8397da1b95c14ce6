"""The lock of a run folder, held for as long as the simulation in it runs.

``held(folder, stop)`` takes an exclusive ``flock`` on ``folder/.lock`` and yields its file
descriptor; the runner hands that descriptor to the YADE child (``Popen(pass_fds=...)``).  An flock
belongs to the open file, not to a process, so the lock is released only when slt *and* the child
have closed it: if slt is killed with -9, its orphaned child (in its own session) keeps the folder
locked until it finishes or dies, and a restart waits here instead of starting the same run again
into the same ``result.h5.tmp``.  Waiting polls the lock, so an interrupt (``stop`` set) is never
stuck behind another process's run.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import threading
from pathlib import Path

from ..errors import RunError, SetupError
from .identity import LOCK

POLL = 0.2  # s between tries of a lock held elsewhere


class Interrupted(RunError):
    """The plan is stopping (Ctrl-C or SIGTERM): no new run starts (runner.RunInterrupted)."""


@contextlib.contextmanager
def held(folder: Path, stop: threading.Event):
    """Yield the fd of folder/.lock once this process holds it exclusively."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd = _open(folder)
    except OSError as err:
        raise SetupError(f"cannot lock run folder {folder}: {err.strerror}") from None
    try:
        _wait(fd, folder, stop)
        yield fd
    finally:
        os.close(fd)  # the lock goes once no child holds the same open file either


@contextlib.contextmanager
def held_if_present(folder: Path, stop: threading.Event):
    """Like ``held`` for a folder that another process may move away: yields False (nothing locked,
    nothing created) when the folder is not there, else True once its lock is held."""
    try:
        fd = _open(folder)
    except (FileNotFoundError, NotADirectoryError):
        yield False
        return
    except OSError as err:
        raise SetupError(f"cannot lock run folder {folder}: {err.strerror}") from None
    try:
        _wait(fd, folder, stop)
        yield True
    finally:
        os.close(fd)


def _open(folder: Path) -> int:
    return os.open(folder / LOCK, os.O_WRONLY | os.O_CREAT | os.O_APPEND | os.O_CLOEXEC, 0o644)


def _wait(fd: int, folder: Path, stop: threading.Event) -> None:
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except BlockingIOError:
            if stop.wait(POLL):
                raise Interrupted(f"run folder {folder.name} not started: interrupted") from None
