"""From a few measured runs to the cost of a whole plan (pure arithmetic, no YADE).

Cost model of one test run (why): the loading lasts a fixed number of P-wave transits of the
specimen (scenes.TRANSITS_TO_PEAK), i.e. a simulated time proportional to its loaded length L over the
wave speed c; the time step is proportional to sqrt(m_min / kn) and so to Rmin / c.  Steps therefore go
as L / Rmin, and each step costs in proportion to the disk count N:

    cost(run) = cost(reference run of the same kind and profile) * (N L / Rmin) / (N_ref L_ref / Rmin_ref)

Genesis is not a loading: its steps are nearly fixed, its cost grows with N only, faster than linearly
(placement and settling), so packings follow a power law N^p fitted through the measured packings.
"""

from __future__ import annotations

import math
from typing import Iterable


def work_units(n_disks: float, length: float, rmin: float) -> float:
    """N * L / Rmin: proportional to disk-steps of a test run (see the module docstring)."""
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
    if sxx == 0.0:
        p = 1.0
    else:
        p = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    a = math.exp(my - p * mx)
    return a, p


def packing_cost(a: float, p: float, n_disks: float) -> float:
    return a * n_disks ** p


def plan_estimate(run_costs: Iterable[float], packing_costs: Iterable[float], workers: int) -> float:
    """Wall time of a plan on `workers` workers: (sum of run costs + packing costs) / workers.

    Perfect sharing (no worker idles); the longest single run is a lower bound as well, so the larger
    of the two is returned.
    """
    runs, packs = list(run_costs), list(packing_costs)
    if workers < 1:
        raise ValueError("workers must be >= 1")
    total = sum(runs) + sum(packs)
    longest = max(runs + packs, default=0.0)
    return max(total / workers, longest)


def fmt_duration(seconds: float | None) -> str:
    """'42 s', '3.5 min', '2.1 h', '4.0 d' — what a person reads at a glance."""
    if seconds is None or (isinstance(seconds, float) and math.isnan(seconds)):
        return "n/a"
    s = float(seconds)
    if s < 90:
        return f"{s:.0f} s" if s >= 10 else f"{s:.1f} s"
    if s < 90 * 60:
        return f"{s / 60:.1f} min"
    if s < 48 * 3600:
        return f"{s / 3600:.1f} h"
    return f"{s / 86400:.1f} d"
