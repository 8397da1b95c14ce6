"""Run one simulation: packing first, then render, launch, wait, classify (the thin driver).

Identity and finishing follow signac: a run's folder is named by the hash of its
spec (with its packing's key) and its template (``identity.plan_run``; the folder's
``spec.json`` holds that spec); a run is *finished* when its result file exists, and the rendered script writes ``<result>.tmp`` and renames it at the
very end, so a process that dies never leaves a file that looks finished.

Statuses: ``ok`` and ``failed`` (the script itself reported failure, e.g.
divergence) come from the result file and are final: a finished run is never
recomputed.  ``timeout`` and ``crashed`` (no result file; the reason goes to
``failure.json``) are retried on the next call.

Each subprocess runs in its own session (process group), so a timeout or an
interruption kills YADE and anything it started, and nothing else.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from . import adoption, folder_lock, integrity, lifetime, templates
from ..errors import SetupError
from ..files import write_atomic
from .identity import (FAILURE, LOCK, LOG, PACKING, RESULT, SCRIPT, SPEC, Planned,  # noqa: F401 (API)
                       plan_packing, plan_run)
from .profile import YadeProfile
from .scenes import SCENES

STATUSES = ("ok", "failed", "timeout", "crashed")
FINAL = ("ok", "failed")  # deterministic outcomes: kept, never recomputed
HEADER_SPEC, HEADER_OUTPUT = "# slt-spec: ", "# slt-output: "
KILL_GRACE = 2.0  # s between SIGTERM and SIGKILL of a run's process group
INTERRUPTED = "interrupted"


# The plan is stopping (Ctrl-C or SIGTERM): no new run starts.  One class for "not started" whether
# the stop came before the folder lock or while waiting for it.
RunInterrupted = folder_lock.Interrupted


@dataclass
class RunResult:
    key: str
    kind: str
    status: str                 # one of STATUSES
    reason: str                 # "" when ok
    path: Path                  # the result file (result.h5 / packing.h5); exists iff finished
    wall_time: float            # s, of the simulation (from the result file when finished)
    cached: bool                # True: found finished, nothing was run
    log: Path
    spec: dict = field(default_factory=dict)  # the full spec, with its packing_key
    attempts: int = 0           # processes launched by this call

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def finished(self) -> bool:
        return self.status in FINAL and self.path.exists()

    def to_dict(self) -> dict:
        d = asdict(self)
        d["path"], d["log"] = str(self.path), str(self.log)
        return d


def is_done(spec, out_dir, template_root=None, kinds=SCENES, *, adopt: bool = False) -> bool:
    """True if the run is finished (ok or failed deterministically) and its result intact
    (``integrity``): run_one would not run it.  A run finished under its legacy key counts (it is
    renamed to its key when ``adopt``; a dry run leaves it where it is)."""
    planned = plan_run(spec, template_root, kinds)
    path = planned.result_path(out_dir)
    if not path.exists():
        if not adopt:
            return adoption.legacy_result(planned, out_dir) is not None
        adoption.adopt(planned, out_dir, _STOP)
    return path.exists() and integrity.problem(path) is None


def read_status(path) -> dict:
    """status, reason, wall_time (and kind, spec) from a finished result or packing file."""
    import h5py  # here, not at import: `slt run-plan --dry-run` on a fresh tree stays light

    def text(v):
        return v.decode() if isinstance(v, bytes) else str(v)

    try:
        with h5py.File(path, "r") as h5:
            attrs = h5.attrs
            status = text(attrs.get("status", "failed"))
            reason = text(attrs.get("reason", ""))
            if status not in FINAL:
                status, reason = "failed", f"result file has unknown status {status!r}"
            return {"status": status, "reason": reason,
                    "wall_time": float(attrs.get("wall_time", 0.0)),
                    "cpu_time": float(attrs.get("cpu_time", 0.0)),
                    "kind": text(attrs.get("kind", "")), "spec": text(attrs.get("spec", "{}"))}
    except OSError as err:
        return {"status": "failed", "reason": f"unreadable result file {path}: {err}",
                "wall_time": 0.0, "cpu_time": 0.0, "kind": "", "spec": "{}"}


# -- stopping --------------------------------------------------------------------------------
_ACTIVE: dict[int, subprocess.Popen] = {}
_ACTIVE_LOCK = threading.Lock()
_STOP = threading.Event()


def stop_all() -> None:
    """Stop starting runs and kill every running run's process group (called on Ctrl-C/SIGTERM)."""
    _STOP.set()
    with _ACTIVE_LOCK:
        procs = list(_ACTIVE.values())
    for proc in procs:
        _kill_group(proc, grace=0.5)


def reset_stop() -> None:
    """Allow runs again (a new plan in the same process, e.g. in tests)."""
    _STOP.clear()


def stopping() -> bool:
    return _STOP.is_set()


def _kill_group(proc: subprocess.Popen, grace: float = KILL_GRACE) -> None:
    for sig in (signal.SIGTERM, signal.SIGKILL):
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, sig)
        try:
            proc.wait(timeout=grace)
            break
        except subprocess.TimeoutExpired:
            continue
    # The leader may be gone while others in its group live on: make sure of the whole group.
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


# -- running ---------------------------------------------------------------------------------
def _check_header(script: str, planned: Planned, output: Path) -> None:
    lines = script.splitlines()[:2]
    if len(lines) < 2 or not lines[0].startswith(HEADER_SPEC) or not lines[1].startswith(HEADER_OUTPUT):
        raise SetupError(f"template {planned.template} must start with '{HEADER_SPEC.strip()}' "
                         f"and '{HEADER_OUTPUT.strip()}' lines (docs/architecture.md)")
    if lines[1][len(HEADER_OUTPUT):].strip() != str(output):
        raise SetupError(f"template {planned.template}: slt-output line is not the context's output")


def _cached(planned: Planned, out_dir, set_aside: bool = False) -> RunResult | None:
    """The finished run, or None: no result, or one that fails its integrity check (moved aside,
    with a note, when ``set_aside``: only under the folder's lock).  Outside that lock a run
    finished under its legacy key is adopted first (the rename needs the run's folder absent)."""
    path = planned.result_path(out_dir)
    if not path.exists() and not set_aside:
        adoption.adopt(planned, out_dir, _STOP)
    if not path.exists():
        return None
    bad = integrity.problem(path)
    if bad is not None:
        if set_aside:
            aside = integrity.set_aside(path)
            _note(f"{path} {bad}; kept as {aside.name}, run {planned.key} runs again")
        return None
    if not planned.spec_path(out_dir).exists():  # the statepoint is known: restore it
        with contextlib.suppress(OSError):
            planned.write_spec(out_dir)
    st = read_status(path)
    return RunResult(key=planned.key, kind=planned.kind, status=st["status"], reason=st["reason"],
                     path=path, wall_time=st["wall_time"], cached=True,
                     log=planned.folder(out_dir) / LOG, spec=planned.spec)


def _render(planned: Planned, out_dir, template_root) -> str:
    output = planned.result_path(out_dir).resolve()
    packing_path = (str(planned.packing.result_path(out_dir).resolve())
                    if planned.packing is not None else None)
    ctx = planned.kinds.context(planned.spec, output=str(output), packing_path=packing_path,
                         run_key=planned.key, template_hash=planned.template_hash)
    script = templates.render(planned.template, ctx, template_root)
    _check_header(script, planned, output)
    return script


def _launch(planned: Planned, out_dir, profile: YadeProfile, timeout: float | None,
            template_root, lock_fd: int) -> RunResult:
    """One attempt, with the folder lock held by the caller on ``lock_fd``: the YADE child inherits
    it, so the folder stays locked as long as the simulation runs, even if slt is killed with -9."""
    folder = planned.folder(out_dir)
    output = planned.result_path(out_dir)
    tmp_output = output.with_name(output.name + ".tmp")
    script_path, log_path, failure_path = folder / SCRIPT, folder / LOG, folder / FAILURE
    planned.write_spec(out_dir)  # the statepoint first: the folder says what it is before anything runs
    write_atomic(script_path, _render(planned, out_dir, template_root))
    for stale in (tmp_output, failure_path, integrity.sidecar(output)):
        stale.unlink(missing_ok=True)

    status = reason = None
    returncode = None
    start = time.monotonic()
    with open(log_path, "a") as log:
        log.write(f"=== slt run {planned.key} ({planned.kind}) {time.strftime('%Y-%m-%d %H:%M:%S')}"
                  f": {' '.join(profile.command(SCRIPT))}\n")
        log.flush()
        try:
            proc = subprocess.Popen(profile.command(SCRIPT), cwd=folder, env=profile.env(),
                                    stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True, pass_fds=(lock_fd,),
                                    preexec_fn=lifetime.preexec_fn())
        except OSError as err:
            raise SetupError(f"cannot start {profile.python}: {err}; run `slt doctor`") from err
        with _ACTIVE_LOCK:
            _ACTIVE[proc.pid] = proc
        try:
            try:
                if _STOP.is_set():
                    # stop_all ran while this thread was in Popen, before the run was registered: it
                    # did not kill this run, and the wait below would last as long as the run
                    raise RunInterrupted(f"run {planned.key} interrupted as it started")
                returncode = proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                _kill_group(proc)
                status, reason = "timeout", f"no result after {timeout:g} s (timeout); killed"
            except BaseException:
                # Ctrl-C in this thread: kill the run, keep nothing partial, record why.
                _kill_group(proc, grace=0.5)
                tmp_output.unlink(missing_ok=True)
                _write_failure(failure_path, "crashed", INTERRUPTED, time.monotonic() - start, None)
                raise
            else:
                _kill_group(proc, grace=0.1)  # stray children of the script, if any
        finally:
            with _ACTIVE_LOCK:
                _ACTIVE.pop(proc.pid, None)
    elapsed = time.monotonic() - start

    if status is None and output.exists():
        bad = integrity.seal(output)  # walked whole, then its sha256 beside it
        if bad is not None:
            aside = integrity.set_aside(output)
            status, reason = "crashed", f"the script's {output.name} {bad} (kept as {aside.name})"
    if status is None and output.exists():
        st = read_status(output)
        return RunResult(key=planned.key, kind=planned.kind, status=st["status"],
                         reason=st["reason"], path=output, wall_time=st["wall_time"] or elapsed,
                         cached=False, log=log_path, spec=planned.spec, attempts=1)
    if status is None:
        status = "crashed"
        reason = INTERRUPTED if _STOP.is_set() else (
            f"exit code {returncode} without {output.name}; last log line: {_last_line(log_path)!r}")
    tmp_output.unlink(missing_ok=True)
    _write_failure(failure_path, status, reason, elapsed, returncode)
    return RunResult(key=planned.key, kind=planned.kind, status=status, reason=reason, path=output,
                     wall_time=elapsed, cached=False, log=log_path, spec=planned.spec, attempts=1)


def _note(message: str) -> None:
    """One line on stderr (the worker's, on a cluster): what the runner did that nobody asked for."""
    print(f"slt: note: {message}", file=sys.stderr, flush=True)


def _write_failure(path: Path, status, reason, elapsed, returncode) -> None:
    write_atomic(path, json.dumps({"status": status, "reason": reason, "wall_time": elapsed,
                                    "returncode": returncode,
                                    "time": time.strftime("%Y-%m-%dT%H:%M:%S")}, indent=1) + "\n")


def _last_line(path: Path, limit: int = 160) -> str:
    try:
        with open(path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            fh.seek(max(0, fh.tell() - 4096))
            lines = [ln for ln in fh.read().decode(errors="replace").splitlines()
                     if ln.strip() and not ln.startswith("=== slt run")]
    except OSError:
        return ""
    return lines[-1][:limit] if lines else ""


def _run_planned(planned: Planned, out_dir, profile, timeout, template_root, retries) -> RunResult:
    cached = _cached(planned, out_dir)
    if cached is not None:
        return cached
    attempts = 0
    with folder_lock.held(planned.folder(out_dir), _STOP) as lock_fd:
        # Another worker, or the orphaned child of a killed slt, may have finished it meanwhile.
        cached = _cached(planned, out_dir, set_aside=True)
        if cached is not None:
            return cached
        while True:
            if _STOP.is_set():
                raise RunInterrupted(f"run {planned.key} not started: interrupted")
            result = _launch(planned, out_dir, profile, timeout, template_root, lock_fd)
            attempts += 1
            result.attempts = attempts
            if result.status in FINAL or attempts > retries or result.reason == INTERRUPTED:
                return result


def ensure_packing(spec, out_dir, profile: YadeProfile | None = None,
                   timeout: float | None = None, template_root=None, retries: int = 0,
                   kinds=SCENES) -> RunResult | None:
    """The test's packing, generated once per packing spec under a lock; None if it needs none."""
    planned = plan_run(spec, template_root, kinds)
    if planned.packing is None:
        return None
    return _run_planned(planned.packing, out_dir, profile or YadeProfile.load(), timeout,
                        template_root, retries)


def run_one(spec, out_dir, profile: YadeProfile | None = None, timeout: float | None = None,
            template_root=None, *, retries: int = 0, kinds=SCENES) -> RunResult:
    """Run one spec (a test or a packing, or a run planned already) unless finished; its packing first.

    ``retries`` relaunches a run that timed out or crashed (never one that finished).
    Raises SetupError for a broken setup (template, interpreter) and RunInterrupted when the
    plan is stopping; every simulation outcome is a RunResult, never an exception.
    """
    if _STOP.is_set():
        raise RunInterrupted("interrupted: no new run starts")
    profile = profile or YadeProfile.load()
    out_dir = Path(out_dir)
    planned = plan_run(spec, template_root, kinds)
    cached = _cached(planned, out_dir)
    if cached is not None:
        return cached
    if planned.packing is not None:
        pack = _run_planned(planned.packing, out_dir, profile, timeout, template_root, retries)
        if not pack.ok:
            return RunResult(key=planned.key, kind=planned.kind, status=pack.status,
                             reason=f"packing {pack.key}: {pack.reason}",
                             path=planned.result_path(out_dir), wall_time=0.0, cached=pack.cached,
                             log=pack.log, spec=planned.spec, attempts=pack.attempts)
    return _run_planned(planned, out_dir, profile, timeout, template_root, retries)


def header_spec(script_text: str) -> dict:
    """The spec a rendered script was made from (its first line), for tools that read scripts."""
    first = script_text.splitlines()[0] if script_text else ""
    if not first.startswith(HEADER_SPEC):
        raise SetupError(f"script lacks the '{HEADER_SPEC.strip()}' line")
    return json.loads(first[len(HEADER_SPEC):])

