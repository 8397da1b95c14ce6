"""The calibration loop on rocks that follow YADE's measured fc and sigma_t against the strength ratio (no YADE),
with the measured relation (the ratio step and its seeded slopes) and without it (table 7's slopes, sigma_t's 0).

    .venv/bin/python benchmarks/research/strength_ratio_loop.py [--profile fast] [--noise 0.04] [--salts 3]

The rocks are tests/synthetic_rock.py's MeasuredRatioModel (tables/yade/reach/strength_ratio.csv at the profile,
the triaxial probe's N_phi against the ratio; docs/strength-ratio-jacobian.md): a grid of true tau_cs/sigma_cn
0.7-3, kk 1.6-3.5, sigma_cn 25 and 60 MPa, mu 0.6 and 1.7; every run scatters by ``--noise`` (a uniform draw per
set, seed and property; ``--salts`` draws of the whole grid); the lab values are the mean of three specimens
(seeds 7-9).  Prints how many calibrations met every target within 10 % in 30 runs, each way.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from simulated_lab import mean_lab  # noqa: E402
from synthetic_rock import TRUTH, MeasuredRatioModel, calibrate  # noqa: E402

from slt_cli.calibrate import reach  # noqa: E402

RATIOS = (0.7, 1.0, 1.5, 2.0, 3.0)
GRID = list(itertools.product(RATIOS, (1.6, 2.6, 3.5), (25e6, 60e6), (0.6, 1.7)))


def one(truth: dict, profile: str, noise: float, salt: int, with_relation: bool):
    model = MeasuredRatioModel(profile, noise, salt)
    lab = mean_lab([model.lab(truth, seed=s) for s in (7, 8, 9)])
    solver, res = calibrate(model, lab, profile=profile if with_relation else None)
    return res.converged, res.runs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", default="fast")
    ap.add_argument("--noise", type=float, default=0.04)
    ap.add_argument("--salts", type=int, default=3)
    a = ap.parse_args(argv)
    reach.MAP = Path("no-bond-range-map.csv")  # the rocks have no bond range: the shipped map must not apply
    rows = {}
    for salt in range(a.salts):
        for r, kk, scn, mu in GRID:
            truth = {**TRUTH, "sigma_cn": scn, "tau_cs": scn * r, "kk": kk, "mu": mu}
            rows[(salt, r, kk, scn, mu)] = [one(truth, a.profile, a.noise, salt, w) for w in (False, True)]
    print(f"profile {a.profile}, scatter {a.noise:.0%} per run, {len(rows)} calibrations each way\n")
    print("| true tau_cs/sigma_cn | rocks | met without the relation | met with it | runs (median), without / with |")
    print("| --- | --- | --- | --- | --- |")
    for r in RATIOS + (None,):
        sub = [v for k, v in rows.items() if r is None or k[1] == r]
        runs = [sorted(x[i][1] for x in sub) for i in (0, 1)]
        print(f"| {'all' if r is None else f'{r:g}'} | {len(sub)} | {sum(x[0][0] for x in sub)} | "
              f"{sum(x[1][0] for x in sub)} | {runs[0][len(sub) // 2]} / {runs[1][len(sub) // 2]} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
