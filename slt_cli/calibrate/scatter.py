"""Seed scatter in the calibration: what one packing seed's value says about the mean over the seeds.

The tolerance is judged on the mean over ``options.seeds`` packing seeds, while most sets run on the first
seed only.  Measured at smoke (43 sets run on seeds 1 and 2 in 29 calibrations, engine.scenes.SEED_SCATTER):
one seed scatters about the mean by 13.0 % in sigma_t, 8.0 % in fc, 8.7 / 6.6 % in the 1 / 6 MPa peaks,
4.4 % in nu and 1.4 % in E, and not by a steady offset: seed 2 / seed 1 in fc went from -14 % to +24 % over
the four sets of one calibration.  Three uses:

- ``offsets``: the mean ln(mean / first seed) per target over the sets run on every seed; a one-seed set
  is judged as its mean would be (what stays steady of a packing's offset);
- ``scatter``: the rms of those ln offsets per target (a one-seed value's typical distance from its mean),
  or, before any set ran on every seed, the profile's expected scatter;
- ``smoothed``: a set's ln errors averaged with every other set's, each carried to it through the
  Jacobian and weighted by its seeds and 1 / (1 + |dx|^2) (dx in lever units), for targets that scatter.
  The step then aims from an estimate of the rock's response at the base rather than from one draw of its
  scatter.  Monte Carlo of the loop with the measured scatter (benchmarks/loop_scatter.py, 300 calibrations each;
  with the give-up margin of solver.py): round trips meeting every target 22 % -> 28 %, a sandstone-like
  rock meeting every target but sigma_t 20 % -> 28 %.
"""

from __future__ import annotations

import math

import numpy as np

TRIAXIAL_KINDS = {"c": "triaxial", "phi": "triaxial"}  # c and phi come from the biaxial peaks


def _first_seed_offsets(points, t) -> list[float]:
    """ln(mean over the seeds / the first seed's value) of target t, for each set run on every seed."""
    return [t.residual(p.values[t.name]) - t.residual(p.per_seed[p.seeds[0]][t.name])
            for p in points if not p.failed and len(p.seeds) > 1 and p.values.get(t.name)
            and p.per_seed.get(p.seeds[0], {}).get(t.name)]


def offsets(points, targets) -> dict:
    out = {}
    for t in targets:
        d = _first_seed_offsets(points, t)
        if d:
            out[t.name] = float(np.mean(d))
    return out


def scatter(points, targets, prior: dict | None = None, measured: bool = False) -> np.ndarray | None:
    """Per target, the rms ln offset over the sets run on every seed (0 where none has the target); before
    any such set, ``prior`` (target kind -> ln scatter) unless ``measured``, else None."""
    if not any(not p.failed and len(p.seeds) > 1 for p in points):
        if measured or not prior:
            return None
        return np.array([prior.get(TRIAXIAL_KINDS.get(t.kind, t.kind), 0.0) for t in targets])
    out = []
    for t in targets:
        d = _first_seed_offsets(points, t)
        out.append(math.sqrt(float(np.mean(np.square(d)))) if d else 0.0)
    return np.array(out)


def smoothed(solver, p) -> np.ndarray:
    """p's ln errors (``solver.residuals``), each target that scatters averaged with the other sets'."""
    r = solver.residuals(p)
    off = solver.seed_offsets()
    sc = solver.seed_scatter()
    for i, t in enumerate(solver.targets):
        if math.isnan(r[i]) or sc is None or sc[i] < 1e-6:  # no scatter: the set's own value is the answer
            continue
        num, den = len(p.seeds) * r[i], float(len(p.seeds))
        for q in solver.points:
            rq = None if q is p or q.failed else solver.res(q, t, off)
            if rq is None:
                continue
            dx = q.x - p.x
            w = len(q.seeds) / (1.0 + float(dx @ dx))
            num += w * (rq - float(solver.J[i] @ dx))
            den += w
        r[i] = num / den
    return r
