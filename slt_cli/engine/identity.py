"""A run's identity and layout, computed once: its key, its folder, its files (signac-style).

``plan_run(spec)`` is the one way a run gets its key: the hash (``spec.run_key``) of the full spec
(the test spec plus its packing's key, never a path) and of its template (``templates.template_hash``,
the one template-hash cache).  The result is a ``Planned`` that callers pass along (executor, runner,
run-plan, calibrate) instead of planning the same spec again.  It also holds its ``legacy_key``: the
key the same run had when template hashes covered the templates' raw text (its packing's legacy key
inside), by which ``adoption`` finds a folder made then.

Layout of an output folder::

    DIR/packings/<key>/spec.json, script.py, log.txt, packing.h5
    DIR/runs/<key>/spec.json, script.py, log.txt, result.h5

``spec.json`` is the statepoint (the full spec, canonical JSON), written atomically before the run
starts, so what a folder holds can be read without opening its HDF5 file.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from ..files import write_atomic
from . import templates
from .scenes import SCENES
from .spec import canonical_json, run_key

SCRIPT, LOG, RESULT, PACKING, FAILURE, LOCK, SPEC = (
    "script.py", "log.txt", "result.h5", "packing.h5", "failure.json", ".lock", "spec.json")


@dataclass(frozen=True)
class Planned:
    """Everything known about a run before it runs: names, keys, files (pure, no I/O beyond
    reading templates)."""

    kind: str
    spec: dict                  # full spec: the test spec plus packing_key (if any)
    key: str
    template: str
    template_hash: str
    packing: "Planned | None" = None
    kinds: object = field(default=SCENES, repr=False, compare=False)  # the registry that planned it
    legacy_key: str | None = None  # the key under raw-text template hashes (adoption.py)

    @property
    def is_packing(self) -> bool:
        return self.kind == "packing"

    def folder(self, out_dir, key: str | None = None) -> Path:
        """The run's folder (``key``: the same run's folder under another key, e.g. its legacy one)."""
        return Path(out_dir) / ("packings" if self.is_packing else "runs") / (key or self.key)

    def result_path(self, out_dir) -> Path:
        return self.folder(out_dir) / (PACKING if self.is_packing else RESULT)

    def spec_path(self, out_dir) -> Path:
        return self.folder(out_dir) / SPEC

    def write_spec(self, out_dir) -> Path:
        """The run's statepoint, beside its result (atomically; rewritten only when it differs)."""
        path = self.spec_path(out_dir)
        text = canonical_json(self.spec) + "\n"
        if not (path.exists() and path.read_text() == text):
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(path, text)
        return path


def plan_packing(pspec: dict, template_root=None, kinds=SCENES) -> Planned:
    template = kinds.template_for(pspec)
    th, raw = templates.template_hashes(template, template_root)
    legacy = run_key(pspec, raw)
    return Planned(kind=pspec.get("kind", "packing"), spec=pspec, key=run_key(pspec, th),
                   template=template, template_hash=th, kinds=kinds, legacy_key=legacy)


def plan_run(spec, template_root=None, kinds=SCENES) -> Planned:
    """The run's key and files; a test spec gets its packing's key, never its path.
    ``kinds``: the registry that knows the spec's kind (its packing, template and context).
    A ``Planned`` is returned as it is (planned once, passed through)."""
    if isinstance(spec, Planned):
        return spec
    if spec.get("kind") == "packing":
        return plan_packing(spec, template_root, kinds)
    pspec = kinds.packing_spec(spec)
    packing = plan_packing(pspec, template_root, kinds) if pspec is not None else None
    full = dict(spec)
    if packing is not None:
        full["packing_key"] = packing.key
    template = kinds.template_for(spec)
    th, raw = templates.template_hashes(template, template_root)
    # the legacy key of a test holds its packing's legacy key, as its folder's spec did then
    legacy = dict(full, packing_key=packing.legacy_key) if packing is not None else full
    legacy_key = run_key(legacy, raw)
    return Planned(kind=spec["kind"], spec=full, key=run_key(full, th), template=template,
                   template_hash=th, packing=packing, kinds=kinds, legacy_key=legacy_key)


def read_spec(folder: Path) -> dict | None:
    """A run folder's statepoint from its spec.json (None when absent or unreadable)."""
    try:
        return json.loads((Path(folder) / SPEC).read_text())
    except (OSError, ValueError):
        return None
