"""`make bench`: the machine and the code a benchmark ran on (CPU, memory, versions, commit, templates)."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def machine_info() -> dict:
    info: dict = {"nproc": os.cpu_count(), "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                info["cpu"] = line.split(":", 1)[1].strip()
                break
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                info["memory_gb"] = int(line.split()[1]) / 1024 ** 2
    except OSError:
        pass
    try:
        from slt_cli.engine.profile import YadeProfile

        info["versions"] = YadeProfile.load().versions()
    except Exception as err:  # noqa: BLE001
        info["versions"] = {"error": str(err)}
    git = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    info["commit"] = git.stdout.strip() if git.returncode == 0 else "none (no commit yet)"
    dirty = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True)
    info["dirty_files"] = len(dirty.stdout.splitlines()) if dirty.returncode == 0 else None
    info["loadavg"] = os.getloadavg()
    return info


def current_template_hashes(raw: bool = False) -> dict:
    """Each template's hash now (``raw``: under the previous scheme, as result files made then hold it)."""
    from slt_cli.engine import templates

    names = ("packing.py.j2",) + tuple(f"{k}.py.j2" for k in ("tension", "brazilian", "ucs", "shear", "biaxial"))
    out = {}
    for n in names:
        try:
            out[n] = templates.raw_template_hash(n) if raw else templates.template_hash(n)
        except Exception:  # noqa: BLE001
            out[n] = None
    return out
