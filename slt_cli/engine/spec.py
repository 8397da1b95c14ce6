"""A run's identity: the hash of everything that determines it (signac-style).

A spec is a plain JSON-able dict; its key is the sha256 of its canonical JSON
(sorted keys, floats as repr) plus the hash of the template that renders it.
Two specs that differ only in key order are the same run.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any


def canonical_json(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def run_key(spec: dict, template_hash: str, length: int = 16) -> str:
    digest = hashlib.sha256()
    digest.update(canonical_json(spec).encode())
    digest.update(b"\0")
    digest.update(template_hash.encode())
    return digest.hexdigest()[:length]
