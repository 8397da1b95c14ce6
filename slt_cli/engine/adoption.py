"""Run folders made when template hashes covered the templates' raw text, taken over under today's keys.

A template's hash covers its substance now (``templates.template_hash``), so every run's key changed
once; a run finished before sits in the folder of its ``Planned.legacy_key`` (the raw-text hashes, its
packing's legacy key in its spec).  Where a run's folder is missing, ``adopt`` renames the legacy folder
to it: one rename, so the folder is there whole under one name or the other, done under the legacy
folder's lock and only for an intact finished result (``integrity``: the seal covers the file's bytes,
not the folder's name).  ``legacy_result`` finds the same result without moving anything (dry runs).

An adopted folder keeps what ran (its result file and script.py hold the legacy key and hash); its
spec.json is rewritten for the new key and log.txt says where it came from.  A legacy key is computed
from the templates' text of today: a folder is found while that text is the one it was made with.
"""

from __future__ import annotations

import contextlib
import os
import threading
import time
from pathlib import Path

from . import folder_lock, integrity
from .identity import LOG, Planned


def _legacy_path(planned: Planned, out_dir) -> Path | None:
    """The result file under the run's legacy key, if there is one."""
    if not planned.legacy_key or planned.legacy_key == planned.key:
        return None
    path = planned.folder(out_dir, planned.legacy_key) / planned.result_path(out_dir).name
    return path if path.exists() else None


def legacy_result(planned: Planned, out_dir) -> Path | None:
    """The run's intact finished result under its legacy key (None: none, or a damaged one)."""
    path = _legacy_path(planned, out_dir)
    return path if path is not None and integrity.problem(path) is None else None


def adopt(planned: Planned, out_dir, stop: threading.Event) -> bool:
    """Rename the run's legacy folder to its folder; True when done.  Only while the run's own folder
    does not exist: a folder made under the new key (an attempt there) is not replaced, the run runs."""
    if _legacy_path(planned, out_dir) is None or planned.folder(out_dir).exists():
        return False
    old, new = planned.folder(out_dir, planned.legacy_key), planned.folder(out_dir)
    with folder_lock.held_if_present(old, stop) as present:
        # under the lock: no simulation runs in it, and another slt may have adopted it meanwhile
        if not present or legacy_result(planned, out_dir) is None:
            return False
        try:
            os.rename(old, new)
        except OSError:  # the run's folder appeared meanwhile: it is that folder's run now
            return False
        with contextlib.suppress(OSError):  # a read-only copy: the result counts all the same
            planned.write_spec(out_dir)
            with open(new / LOG, "a") as log:
                log.write(f"=== slt adopted {old.name} as {new.name} {time.strftime('%Y-%m-%d %H:%M:%S')}: "
                          "its key when template hashes covered comments; the result and script.py "
                          "are that run's\n")
    return True
