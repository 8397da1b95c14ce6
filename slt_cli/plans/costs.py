"""What a run costs in wall time: measured medians from finished runs, else a default table.

The defaults are rough one-thread guesses (the YADE notes: a bonded 2D UCS of 651 disks
took 48 s); as soon as runs of a (kind, profile) have finished in the output folder,
their median replaces the guess.  Used by ``slt run-plan --dry-run`` and the progress ETA.
"""

from __future__ import annotations

import json
import statistics
from pathlib import Path

# seconds per run, one thread: DEFAULT_COST[kind][profile].  Measured once here (loaded 2-core
# machine, 2026-12-14): smoke packing 1.3 s (475 disks), smoke tension 8.0 s; the rest are guesses.
DEFAULT_COST = {
    "packing":   {"smoke": 2.0,  "fast": 30.0,  "paper": 300.0},
    "tension":   {"smoke": 8.0,  "fast": 60.0,  "paper": 900.0},
    "brazilian": {"smoke": 10.0, "fast": 60.0,  "paper": 900.0},
    "ucs":       {"smoke": 15.0, "fast": 90.0,  "paper": 1200.0},
    "shear":     {"smoke": 15.0, "fast": 90.0,  "paper": 1200.0},
    "biaxial":   {"smoke": 20.0, "fast": 120.0, "paper": 1500.0},
}
FALLBACK_COST = 60.0  # an unknown kind or profile


def default_cost(kind: str, profile: str | None) -> float:
    return DEFAULT_COST.get(kind, {}).get(profile or "fast", FALLBACK_COST)


def cost_class(spec: dict) -> tuple[str, str | None]:
    """What runs of similar cost share: (kind, profile).  Packing specs carry no profile, so all
    packings of an output folder share one median (one folder usually holds one profile)."""
    return spec.get("kind", ""), spec.get("profile")


def measured_costs(out_dir) -> dict[tuple[str, str | None], list[float]]:
    """(kind, profile) -> wall times of the finished runs and packings in out_dir."""
    from ..engine.runner import PACKING, RESULT, read_status

    out: dict[tuple[str, str | None], list[float]] = {}
    out_dir = Path(out_dir)
    for sub, name in (("runs", RESULT), ("packings", PACKING)):
        for path in sorted((out_dir / sub).glob(f"*/{name}")):
            st = read_status(path)
            if st["wall_time"] <= 0:
                continue
            try:
                spec = json.loads(st["spec"])
            except ValueError:
                spec = {}
            kind, label = cost_class(spec)
            out.setdefault((st["kind"] or kind, label), []).append(st["wall_time"])
    return out


class CostModel:
    """Median measured cost per (kind, profile), falling back to the default table."""

    def __init__(self, measured: dict | None = None):
        self.measured = {k: statistics.median(v) for k, v in (measured or {}).items() if v}

    @classmethod
    def from_out_dir(cls, out_dir) -> "CostModel":
        return cls(measured_costs(out_dir))

    def cost(self, kind: str, profile: str | None, default_profile: str | None = None) -> tuple[float, str]:
        """(seconds, "measured" | "default"); `default_profile` picks the default-table column
        when `profile` is a size class (packings)."""
        if (kind, profile) in self.measured:
            return self.measured[(kind, profile)], "measured"
        return default_cost(kind, default_profile or profile), "default"


def estimate_seconds(costs: list[float], workers: int) -> float:
    """Wall time of independent runs on `workers` workers (longest-first greedy bound)."""
    if not costs:
        return 0.0
    loads = [0.0] * max(1, workers)
    for c in sorted(costs, reverse=True):
        i = loads.index(min(loads))
        loads[i] += c
    return max(loads)
