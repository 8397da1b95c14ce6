"""What a run costs in wall time: measured medians from finished runs, else a guessed table.

The table holds rough one-thread guesses (the YADE notes: a bonded 2D UCS of 651 disks
took 48 s), labelled "guessed"; as soon as runs of a (kind, profile) have finished in the output
folder, their median replaces the guess ("measured").  Packings carry no profile: their measured
cost is scaled per disk to the packing asked for ("scaled per disk from N measured packings"),
never passed off as a measurement of another size.  Used by ``slt run-plan --dry-run``,
``slt calibrate --dry-run`` and the progress ETA.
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
GUESSED, MEASURED = "guessed", "measured"
PER_DISK = "per disk"  # measured_costs' class of packing costs: seconds per disk


def default_cost(kind: str, profile: str | None) -> float:
    return DEFAULT_COST.get(kind, {}).get(profile or "fast", FALLBACK_COST)


def cost_class(spec: dict) -> tuple[str, str | None]:
    """What runs of similar cost share: (kind, profile).  Packing specs carry no profile, so all
    packings of an output folder share one median (one folder usually holds one profile)."""
    return spec.get("kind", ""), spec.get("profile")


def packing_disks(pspec: dict) -> int | None:
    """The disks a packing spec asks for (None if the spec does not say its geometry)."""
    from ..engine.genesis import estimate_disks
    try:
        return estimate_disks(pspec["width"], pspec["height"], pspec["rmin"], pspec["ratio"],
                              pspec.get("porosity", 0.16))
    except (KeyError, TypeError):
        return None


def measured_costs(out_dir) -> dict[tuple[str, str | None], list[float]]:
    """(kind, profile) -> wall times of the finished runs in out_dir; ("packing", PER_DISK) ->
    seconds per disk of its finished packings."""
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
            if sub == "packings":
                disks = packing_disks(spec)
                if disks:
                    out.setdefault(("packing", PER_DISK), []).append(st["wall_time"] / disks)
                continue
            out.setdefault((st["kind"] or kind, label), []).append(st["wall_time"])
    return out


class CostModel:
    """Median measured cost per (kind, profile), falling back to the default table."""

    def __init__(self, measured: dict | None = None):
        self.counts = {k: len(v) for k, v in (measured or {}).items() if v}
        self.measured = {k: statistics.median(v) for k, v in (measured or {}).items() if v}

    @classmethod
    def from_out_dir(cls, out_dir) -> "CostModel":
        return cls(measured_costs(out_dir))

    def cost(self, kind: str, profile: str | None) -> tuple[float, str]:
        """(seconds, "measured" | "guessed") of one test run."""
        if (kind, profile) in self.measured:
            return self.measured[(kind, profile)], MEASURED
        return default_cost(kind, profile), GUESSED

    def packing_cost(self, pspec: dict, profile: str | None) -> tuple[float, str]:
        """(seconds, how) of one packing: measured packings scaled per disk, else the profile's guess."""
        disks = packing_disks(pspec)
        rate = self.measured.get(("packing", PER_DISK))
        if rate is not None and disks:
            n = self.counts[("packing", PER_DISK)]
            return rate * disks, f"scaled per disk from {n} measured packing{'s' if n > 1 else ''}"
        return default_cost("packing", profile), GUESSED


def estimate_seconds(costs: list[float], workers: int) -> float:
    """Wall time of independent runs on `workers` workers (longest-first greedy bound)."""
    if not costs:
        return 0.0
    loads = [0.0] * max(1, workers)
    for c in sorted(costs, reverse=True):
        i = loads.index(min(loads))
        loads[i] += c
    return max(loads)
