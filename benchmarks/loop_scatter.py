"""The calibration loop under smoke's seed scatter, on synthetic rocks (no YADE): how often it meets every
target within 10 % in 30 runs.

    .venv/bin/python benchmarks/loop_scatter.py [--reps 60]

The rocks are tests/test_calibrate_solver.py's model (the paper's equation forms, other coefficients than
the Jacobian's seed) with a seed scatter that changes from set to set, as measured at smoke: seed 2 / seed 1
gave fc -14 % to +24 % and sigma_t -23 % to +26 % over four sets of one calibration.  Each value of a run is
the model's times exp(SD * z), z drawn from the hash of (rep, seed, property, micro set): the same set on
the same seed gives the same value (a finished run is reused), another set or seed a new draw; SD is the
scatter measured at smoke (below).  The lab values are one
specimen's (seed 7), as in benchmarks/roundtrip.py.  Prints the share of calibrations that met every
target, the runs used and the worst error's median and 90th percentile.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import test_calibrate_solver as T  # noqa: E402

# one seed's ln scatter at smoke, measured: 31 sets run on seeds 1 and 2 in 20 smoke calibrations (sandstone,
# round trips; 2026-12-15): sd of ln(seed 2 / seed 1) / sqrt 2 -> sigma_t 0.138, fc 0.091, E 0.015, nu 0.051,
# the 1 and 6 MPa peaks 0.080 and 0.063; mean ln(seed 2 / seed 1) -0.04, +0.02, -0.04, +0.04, -0.06, -0.03
SD = {"sigma_t": 0.138, "fc": 0.091, "E": 0.015, "nu": 0.051, "tx1": 0.080, "tx6": 0.063}
BIAXIAL_OFFSET = {2: (-0.06, -0.03)}                                     # seed -> ln offset at 1, 6 MPa
ROCKS = [T.TRUTH,
         {**T.TRUTH, "sigma_cn": 25e6, "tau_cs": 30e6, "kk": 3.0, "E_c": 8e9, "mu": 0.6},
         {**T.TRUTH, "sigma_cn": 60e6, "tau_cs": 150e6, "kk": 1.6, "E_c": 30e9, "mu": 2.5},
         {**T.TRUTH, "sigma_cn": 40e6, "tau_cs": 28e6, "kk": 1.6, "E_c": 20e9, "mu": 0.6},
         {**T.TRUTH, "sigma_cn": 25e6, "tau_cs": 50e6, "kk": 2.6, "E_c": 12e9, "mu": 1.7}]


class Scattered(T.Model):
    def __init__(self, rep: int):
        super().__init__()
        self.rep = rep

    def z(self, m: dict, seed: int, name: str) -> float:
        key = json.dumps([self.rep, seed, name, {k: round(float(v), 6) for k, v in sorted(m.items())}])
        return float(np.random.default_rng(int(hashlib.sha1(key.encode()).hexdigest()[:12], 16)).standard_normal())

    def macro(self, m, seed):
        v = super().macro(m, seed)
        out = {k: v[k] * math.exp(SD[k] * self.z(m, seed, k)) for k in ("sigma_t", "fc", "E", "nu")}
        n_phi = (v["tx"](1e6) - v["tx"](0.0)) / 1e6
        off = BIAXIAL_OFFSET.get(seed, (0.0, 0.0))
        z1, z6 = self.z(m, seed, "tx1"), self.z(m, seed, "tx6")
        fc0 = self.fc(m)

        def tx(s3):
            low = s3 < 3e6
            return (self.bx * fc0 + s3 * n_phi) * math.exp(off[0] + SD["tx1"] * z1 if low else off[1] + SD["tx6"] * z6)
        out["tx"] = tx
        return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=60, help="scatter draws per rock")
    a = ap.parse_args(argv)
    met, runs, worst = [], [], []
    for truth in ROCKS:
        for rep in range(a.reps):
            model = Scattered(rep)
            solver, res = T.calibrate(model, model.lab(truth, seed=7), tolerance=0.10)
            met.append(res.converged)
            runs.append(res.runs)
            errs = [abs(t.error(res.final.values[t.name])) for t in solver.targets] if res.final else [math.inf]
            worst.append(max(errs))
    print(f"met every target: {sum(met)}/{len(met)} ({np.mean(met):.0%}); runs mean {np.mean(runs):.1f}; "
          f"worst error median {np.median(worst):.3f}, 90th percentile {np.percentile(worst, 90):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
