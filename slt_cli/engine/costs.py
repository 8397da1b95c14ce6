"""What a run costs in wall time: measured medians from finished runs, else a guessed table; and how
a few measured runs extrapolate to other sizes and to a whole plan (the one cost model of slt).

The table holds rough one-thread guesses, labelled "guessed"; as soon as runs of a (kind, profile)
have finished in the output folder, their median replaces the guess ("measured").  Packings carry no
profile: their measured cost is scaled per disk to the packing asked for ("scaled per disk from N
measured packings"), never passed off as a measurement of another size.  Used by ``slt run-plan --dry-run``,
``slt calibrate --dry-run``, the progress ETA and ``make bench``.

Scaling a test run to another size (why): the loading lasts a fixed number of P-wave transits of the
specimen (scenes.TRANSITS_TO_PEAK), i.e. a simulated time proportional to its loaded length L over the
wave speed c; the time step is proportional to sqrt(m_min / kn) and so to Rmin / c.  Steps therefore go
as L / Rmin, and each step costs in proportion to the disk count N:

    cost(run) = cost(reference run of the same kind and profile) * (N L / Rmin) / (N_ref L_ref / Rmin_ref)

Genesis is not a loading: its steps are nearly fixed, its cost grows with N only, faster than linearly
(placement and settling), so packings follow a power law N^p fitted through the measured packings.
A plan's wall time: its packings first, then its tests, each phase spread over the workers
(``plan_seconds``).
"""

from __future__ import annotations

import json
import math
import statistics
from pathlib import Path
from typing import Iterable

from ..calibrate import reach

# seconds per run, one thread: DEFAULT_COST[kind][profile]; mostly guesses (docs/decisions.md, cost model)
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
PER_UNIT = "per unit"  # measured_costs' second key of a test kind's seconds per work unit (N L / Rmin)
# CPU seconds of table 3's run of each kind as `make bench` measures it (REFERENCE_LOADING; how and
# when: docs/decisions.md): REFERENCE_COST[kind][profile]; CPU time, which sharing cores barely inflates
REFERENCE_COST: dict[str, dict[str, float]] = {
    "tension": {"smoke": 3.9, "fast": 46.1}, "brazilian": {"smoke": 3.7, "fast": 30.0},
    "ucs": {"smoke": 4.7, "fast": 42.2}, "shear": {"smoke": 7.3, "fast": 50.2},
    "biaxial": {"smoke": 19.3, "fast": 83.6},
}
# CPU time of a run at bond range 1 over the same run's at 0, per profile, measured on calibrations' runs:
# the map's cost_factor is a loaded wall-time ratio, so its curve is rescaled to this value at gamma 1
GAMMA1_CPU_FACTOR = {"smoke": 3.2, "fast": 7.4}
# the same runs at another loading rate: RATE_COST[kind][profile][rate_factor]; else the rate-1 cost / rate
RATE_COST: dict[str, dict[str, dict[float, float]]] = {
    "tension": {"fast": {0.5: 85.3, 2.0: 22.3}}, "brazilian": {"fast": {0.5: 52.5, 2.0: 16.7}}, "ucs": {"fast": {0.5: 67.7}},
}
# profile -> (CPU seconds, disks) of a measured packing; that profile's packings scale per disk from it
REFERENCE_PACKING = {"fast": (6.7, 2953)}
REFERENCE_LOADING = {"shear": {"normal_stress": 2e6}, "biaxial": {"confining": 2e6}}
REFERENCE = "measured reference run (make bench), scaled by N·L/Rmin"


def default_cost(kind: str, profile: str | None) -> float:
    return DEFAULT_COST.get(kind, {}).get(profile or "fast", FALLBACK_COST)


def cost_class(spec: dict) -> tuple[str, str | None]:
    """What runs of similar cost share: (kind, profile).  Packing specs carry no profile, so all
    packings of an output folder share one median (one folder usually holds one profile)."""
    return spec.get("kind", ""), spec.get("profile")


def packing_disks(pspec: dict) -> int | None:
    """The disks a packing spec asks for (None if the spec does not say its geometry)."""
    from .genesis import estimate_disks
    try:
        return estimate_disks(pspec["width"], pspec["height"], pspec["rmin"], pspec["ratio"],
                              pspec.get("porosity", 0.16))
    except (KeyError, TypeError):
        return None


# Disk-steps per N·L/Rmin against Rmax/Rmin, relative to ratio 1.67 (measured: docs/decisions.md): a
# wide size distribution takes fewer steps, its smallest disks touching larger, softer ones (a longer dt).
# Linear in between, constant beyond the ends; a kind not listed has 1.
RATIO_FACTOR = {
    "tension": ((1.2, 0.96), (1.67, 1.0), (2.0, 1.01), (3.0, 0.94), (4.0, 0.83), (5.0, 0.80), (6.0, 0.76),
                (7.0, 0.69)),
    "ucs": ((1.2, 1.02), (1.67, 1.0), (2.0, 0.82), (3.0, 0.65), (4.0, 0.50), (5.0, 0.39)),
    "brazilian": ((1.0, 0.98), (2.0, 1.01), (3.0, 0.99), (4.0, 0.89), (5.0, 0.84), (6.0, 0.75), (7.0, 0.77),
                  (8.0, 0.73)),
}


def ratio_factor(kind: str, ratio: float) -> float:
    """RATIO_FACTOR of kind at Rmax/Rmin = ratio."""
    pts = RATIO_FACTOR.get(kind)
    if not pts:
        return 1.0
    xs, ys = zip(*pts)
    if ratio <= xs[0]:
        return ys[0]
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if ratio <= x1:
            return y0 + (y1 - y0) * (ratio - x0) / (x1 - x0)
    return ys[-1]


def run_units(spec: dict, kinds=None) -> float | None:
    """N * L / Rmin of a test spec (work_units) times its kind's RATIO_FACTOR, None if the registry
    cannot size it."""
    from . import scenes
    from .kinds import KINDS

    kinds = kinds or KINDS
    try:
        width, height = scenes.specimen_size(spec, kinds)
        length = width if kinds[spec["kind"]].loads_width else height
        units = work_units(scenes.estimated_disks(spec, kinds), length, spec["micro"]["rmin"])
        return units * ratio_factor(spec["kind"], float(spec["micro"]["ratio"]))
    except (KeyError, TypeError, ValueError, AttributeError):
        return None


def default_units(kind: str, profile: str | None, kinds=None) -> float | None:
    """run_units of kind's default spec at profile (the specimen a guessed cost is for)."""
    from . import scenes
    from .kinds import KINDS

    try:
        return run_units(scenes.test_spec(kind, profile=profile or "fast", kinds=kinds or KINDS), kinds)
    except Exception:  # noqa: BLE001 - a kind the registry cannot build has no usual size
        return None


def run_seconds(st: dict) -> float:
    """A finished run's cost: its CPU time where the result records it (a shared machine does not
    inflate it), else its wall time."""
    return st.get("cpu_time") or st["wall_time"]


def gamma_factor(spec: dict) -> float:
    """A spec's CPU time over the same run's at bond range 0 (1 at gamma 0): the map's curve in gamma,
    raised to the power that gives GAMMA1_CPU_FACTOR at gamma 1."""
    try:
        gamma = float(spec.get("micro", {}).get("bond_range", 0.0))
    except (TypeError, ValueError, AttributeError):
        return 1.0
    profile = spec.get("profile") or "fast"
    if gamma <= 0:
        return 1.0
    wall, wall1 = reach.cost_factor(gamma, profile), reach.cost_factor(1.0, profile)
    cpu1 = GAMMA1_CPU_FACTOR.get(profile)
    if not cpu1 or wall <= 0 or wall1 <= 1.0:
        return wall
    return wall ** (math.log(cpu1) / math.log(wall1))


def measured_costs(out_dir, kinds=None) -> dict[tuple[str, str | None], list[float]]:
    """(kind, profile) -> seconds of the finished runs in out_dir (run_seconds); (kind + "/" + PER_UNIT,
    profile) -> their seconds per work unit; ("packing", PER_DISK) -> seconds per disk of its packings."""
    from .runner import PACKING, RESULT, read_status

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
            kind = st["kind"] or kind
            out.setdefault((kind, label), []).append(run_seconds(st))
            units = run_units(spec, kinds) if st["status"] == "ok" else None
            if units:  # per unit at bond range 0: run_cost applies a spec's own range factor
                units *= gamma_factor(spec)
                out.setdefault((f"{kind}/{PER_UNIT}", label), []).append(run_seconds(st) / units)
    return out


class CostModel:
    """Median measured cost per (kind, profile), falling back to the measured reference runs scaled
    by work units (REFERENCE_COST), then to the guessed table."""

    def __init__(self, measured: dict | None = None, kinds=None):
        self.counts = {k: len(v) for k, v in (measured or {}).items() if v}
        self.measured = {k: statistics.median(v) for k, v in (measured or {}).items() if v}
        self.kinds = kinds

    @classmethod
    def from_out_dir(cls, out_dir, kinds=None) -> "CostModel":
        return cls(measured_costs(out_dir, kinds), kinds)

    def cost(self, kind: str, profile: str | None) -> tuple[float, str]:
        """(seconds, "measured" | "guessed") of one test run."""
        if (kind, profile) in self.measured:
            return self.measured[(kind, profile)], MEASURED
        return default_cost(kind, profile), GUESSED

    def run_cost(self, spec: dict) -> tuple[float, str]:
        """(seconds, how) of one test run of this spec, times the bond range's measured run-time factor
        (bonds per disk grow with gamma; reach.cost_factor) when it has one."""
        seconds, how = self._run_cost(spec)
        factor = gamma_factor(spec)
        if factor != 1.0:
            return seconds * factor, f"{how}, x{factor:.2g} for bond range {spec['micro']['bond_range']:g}"
        return seconds, how

    def _run_cost(self, spec: dict) -> tuple[float, str]:
        """(seconds, how) at bond range 0: the folder's finished runs of its kind and profile per work
        unit, else the measured reference run, both scaled to the spec's N L / Rmin; else cost()."""
        kind, profile = spec.get("kind", ""), spec.get("profile")
        units = run_units(spec, self.kinds)
        per_unit = self.measured.get((f"{kind}/{PER_UNIT}", profile))
        if units and per_unit:
            n = self.counts[(f"{kind}/{PER_UNIT}", profile)]
            return per_unit * units, f"{MEASURED} ({n} run{'s' if n > 1 else ''}), scaled by N·L/Rmin"
        rate = float(spec.get("numerics", {}).get("rate_factor", 1.0))
        ref = reference_cost(kind, profile, rate) if self.kinds is None else None  # real kinds only
        if units and ref:
            return ref[0] * units / ref[1], ref[2]
        seconds, how = self.cost(kind, profile)
        usual = default_units(kind, profile, self.kinds) if units else None
        if usual and abs(units / usual - 1.0) > 0.01:  # a guess is for the profile's usual specimen
            return seconds * units / usual, f"{how}, scaled by N·L/Rmin"
        return seconds, how

    def packing_cost(self, pspec: dict, profile: str | None) -> tuple[float, str]:
        """(seconds, how) of one packing: measured packings scaled per disk, else the profile's guess."""
        disks = packing_disks(pspec)
        rate = self.measured.get(("packing", PER_DISK))
        if rate is not None and disks:
            n = self.counts[("packing", PER_DISK)]
            return rate * disks, f"scaled per disk from {n} measured packing{'s' if n > 1 else ''}"
        ref = REFERENCE_PACKING.get(profile or "")
        if disks and ref and self.kinds is None:
            return ref[0] * disks / ref[1], "measured reference packing, scaled per disk"
        return default_cost("packing", profile), GUESSED


def reference_cost(kind: str, profile: str | None, rate: float = 1.0) -> tuple[float, float, str] | None:
    """(CPU seconds, work units, how) of the measured reference run of kind at profile and loading rate
    (REFERENCE_COST, RATE_COST; a rate not measured: the rate-1 run's cost / rate)."""
    seconds = REFERENCE_COST.get(kind, {}).get(profile or "")
    if not seconds:
        return None
    how = REFERENCE
    if rate != 1.0:
        at = RATE_COST.get(kind, {}).get(profile or "", {}).get(rate)
        seconds, how = (at, f"{REFERENCE} (at rate x{rate:g})") if at else (
            seconds / rate, f"{REFERENCE} (rate x1 / {rate:g})")
    from . import scenes

    units = run_units(scenes.test_spec(kind, profile=profile, loading=dict(REFERENCE_LOADING.get(kind, {}))))
    return (seconds, units, how) if units else None


def estimate_seconds(costs: list[float], workers: int) -> float:
    """Wall time of independent runs on `workers` workers (longest-first greedy bound)."""
    if not costs:
        return 0.0
    loads = [0.0] * max(1, workers)
    for c in sorted(costs, reverse=True):
        i = loads.index(min(loads))
        loads[i] += c
    return max(loads)


def plan_seconds(run_costs: Iterable[float], packing_costs: Iterable[float], workers: int) -> float:
    """Wall time of a plan: its packings are built first, then its tests, each phase spread over the
    workers (``estimate_seconds``)."""
    if workers < 1:
        raise ValueError("workers must be >= 1")
    return estimate_seconds(list(packing_costs), workers) + estimate_seconds(list(run_costs), workers)


# -- scaling measured runs to other sizes (the module docstring) ----------------------------------
def work_units(n_disks: float, length: float, rmin: float) -> float:
    """N * L / Rmin: proportional to disk-steps of a test run."""
    if n_disks <= 0 or length <= 0 or rmin <= 0:
        raise ValueError(f"work_units needs positive N, L, Rmin; got {n_disks}, {length}, {rmin}")
    return n_disks * length / rmin


def scaled_cost(ref_cost: float, ref_units: float, units: float) -> float:
    """A reference run's cost scaled to a run of `units` work units."""
    return ref_cost * units / ref_units


def power_law(points: Iterable[tuple[float, float]]) -> tuple[float, float]:
    """(a, p) with cost = a * N^p, least squares in log-log through (N, cost) points.

    One point gives p = 1 (linear in N: the cheapest honest guess); points with the same N are averaged.
    """
    pts = [(float(n), float(c)) for n, c in points if n > 0 and c > 0]
    if not pts:
        raise ValueError("power_law needs at least one (N, cost) point with N, cost > 0")
    xs = [math.log(n) for n, _ in pts]
    ys = [math.log(c) for _, c in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    p = 1.0 if sxx == 0.0 else sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return math.exp(my - p * mx), p


def power_law_cost(a: float, p: float, n_disks: float) -> float:
    """A packing's cost from the power law (a, p) of ``power_law``."""
    return a * n_disks ** p
