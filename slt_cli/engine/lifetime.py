"""How long a run's YADE process may outlive the process that started it.

By default a run lives in its own session and is killed by the runner on timeout, Ctrl-C
or SIGTERM.  A Dask worker can die without running any of that (killed, node lost); the
scheduler then gives its runs to another worker, and an orphaned YADE left running would
rename its ``result.h5.tmp`` over the name the new attempt is writing, so a partial file
could look finished.  ``die_with_worker()`` (called on every Dask worker by
engine/dask_executor.py) makes each run started afterwards get SIGKILL when the thread
waiting on it dies: Linux's prctl(PR_SET_PDEATHSIG), which survives the exec of YADE's
interpreter.  Elsewhere it is a no-op.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal

_PR_SET_PDEATHSIG = 1
_PRCTL = None  # libc's prctl, looked up before any fork (nothing to resolve in the child)


def die_with_worker() -> bool:
    """From now on, runs in this process die with their waiting thread; False if unsupported."""
    global _PRCTL
    if _PRCTL is None:
        with contextlib.suppress(OSError, AttributeError):
            _PRCTL = ctypes.CDLL(None, use_errno=True).prctl
    return _PRCTL is not None


def preexec_fn():
    """What subprocess.Popen runs in the child before exec: None unless die_with_worker()."""
    return _die_with_parent if _PRCTL is not None else None


def _die_with_parent() -> None:
    parent = os.getppid()
    if _PRCTL(_PR_SET_PDEATHSIG, signal.SIGKILL) != 0:
        os._exit(126)
    if os.getppid() != parent:  # the worker died between fork and prctl
        os._exit(1)
