"""What the strength ratio tau_cs/sigma_cn moves on YADE, measured from the committed runs, beside what the
calibration's seeded Jacobian assumes (slt_cli/calibrate/levers.py seed_jacobian).

    .venv/bin/python benchmarks/research/strength_ratio_jacobian.py [--curve tables/yade/reach/strength_ratio.csv]

Reads (no run is made):
- plan C at smoke and fast (UCS over sigma_cn x tau_cs, table 3's model): fc/sigma_cn against the ratio;
- plan D at smoke (UCS at ratios 0.5, 1, 2 on 13 geometries x 8 kk): the same slope across geometries and kk;
- the Brazilian sigma_t of table 3's model, sigma_cn 20 MPa: docs/data/ratio-below-2-smoke.csv (ratios 0.5-1.5,
  seeds 1, 2), the hard-case matrix (0.25, 2, 10) and the reachable map (2, 5) at smoke; the map at fast (2);
- plan BR at smoke (Brazilian at tau_cs 50 MPa, sigma_cn 1-30 MPa on 52 geometries): sigma_t/sigma_cn at
  ratios 1.67-50;
- the triaxial probe (docs/cbm-on-yade.md, "What moves the triaxial peaks": UCS and biaxial peaks at 1 and
  6 MPa against the ratio and mu, smoke, three seeds), plans G, H (direct shear) and E (UCS over mu).
Prints the measured d ln(property)/d ln(tau_cs/sigma_cn) and d ln(property)/d ln(mu) on segments of the ratio
beside the seed's entries there.  ``--curve`` writes the relation the calibration reads
(slt_cli/calibrate/reach.py, ``ratio_curve``): per profile, fc/sigma_cn and sigma_t/sigma_cn against the
ratio over their values at the largest ratio, and fc/sigma_t's factor (docs/strength-ratio-jacobian.md).
"""

from __future__ import annotations

import argparse
import csv
import math
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from slt_cli import lookup  # noqa: E402
from slt_cli.calibrate import levers as L  # noqa: E402

PLANS = ROOT / "tables" / "yade" / "plans"
FAST_PLANS = ROOT / "tables" / "yade" / "fast" / "plans"
DATA = ROOT / "docs" / "data"
GRID = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 5.0)  # the ratios the relation is tabulated at
SATURATED = 3.0  # fc and sigma_t no longer change with the ratio from here (plan C, BR): the reference


def plan(name: str, fast: bool = False) -> pd.DataFrame:
    d = pd.read_csv((FAST_PLANS if fast else PLANS) / name / "results.csv.gz")
    return d[d.status == "ok"].copy()


def loglog(xs, ys, x: float) -> float:
    """ln-ln interpolation, constant beyond the ends."""
    return float(np.exp(np.interp(math.log(x), np.log(xs), np.log(ys))))


def slope(f, a: float, b: float) -> float:
    return math.log(f(b) / f(a)) / math.log(b / a)


# --- fc against the ratio (plan C: sigma_cn and tau_cs each 5-70 MPa) ----------------------------------

def fc_curve(fast: bool):
    """(ratios, median fc/sigma_cn over the sigma_cn at each ratio): fc is proportional to the strengths
    at a fixed ratio (plan C's ratio-1 runs: fc/sigma_cn within 5 % from sigma_cn 5 to 50 MPa)."""
    d = plan("C", fast)
    g = (d.fc_MPa / d.sigma_cn_MPa).groupby(d.strength_ratio.round(4)).median()
    return list(g.index), list(g.values)


def plan_d_slopes() -> pd.DataFrame:
    """d ln fc/d ln ratio on 0.5-1 and 1-2 per geometry and kk (plan D, sigma_cn 20 MPa)."""
    d = plan("D")
    t = d.pivot_table(index=["rmin_mm", "ratio", "kk"], columns="strength_ratio", values="fc_MPa")
    out = pd.DataFrame({"0.5-1": np.log(t[1.0] / t[0.5]) / math.log(2), "1-2": np.log(t[2.0] / t[1.0]) / math.log(2)})
    return out


# --- sigma_t against the ratio ---------------------------------------------------------------------------

def sigma_t_smoke() -> pd.DataFrame:
    """Table 3's model at sigma_cn 20 MPa, smoke: Brazilian sigma_t and UCS fc per ratio and seed."""
    rows = []
    for name in ("ratio-below-2-smoke.csv", "strength-ratio-smoke.csv", "strength-ratio-smoke-q5.csv"):
        d = pd.read_csv(DATA / name)
        d = d[d.bond_range == 0.0]
        rows += [(r.strength_ratio, int(r.seed), r.sigma_t_MPa, r.fc_MPa) for r in d.itertuples()]
    m = pd.read_csv(DATA / "stability-matrix.csv")
    for case, ratio in (("tau/sigma=0.25, gamma=0", 0.25), ("tau/sigma=10, gamma=0", 10.0)):
        sub = m[(m.case == case) & (m.bond_range == 0.0)]
        b, u = sub[sub.test == "brazilian"], sub[sub.test == "ucs"]
        for s in sorted(set(b.seed) & set(u.seed)):
            rows.append((ratio, int(s), float(b[b.seed == s].value_MPa.iloc[0]), float(u[u.seed == s].value_MPa.iloc[0])))
    out = pd.DataFrame(rows, columns=["ratio", "seed", "sigma_t", "fc"]).drop_duplicates(["ratio", "seed"])
    return out.sort_values(["ratio", "seed"])


def seed_means(d: pd.DataFrame) -> pd.DataFrame:
    """Seed means per ratio; a ratio run on seed 1 only is scaled by the mean/seed 1 of the largest ratio run
    on both (where fc and sigma_t no longer move with the ratio, the seeds differ by a steady offset)."""
    both = d.groupby("ratio").filter(lambda g: len(g) >= 2)
    one = d.groupby("ratio").filter(lambda g: len(g) < 2)
    means = both.groupby("ratio")[["sigma_t", "fc"]].mean()
    s1 = both[both.seed == 1].set_index("ratio")[["sigma_t", "fc"]]
    ref = max(s1.index)
    for r, g in one.groupby("ratio"):
        means.loc[r] = g[["sigma_t", "fc"]].iloc[0].values * (means.loc[ref] / s1.loc[ref]).values
    return means.sort_index()


def br_ratio_factors() -> pd.DataFrame:
    """Plan BR: sigma_t/sigma_cn at each ratio over its value at ratio 10, per geometry (52)."""
    d = plan("BR")
    d["g"] = d.sigma_t_MPa / d.sigma_cn_MPa
    t = d.pivot_table(index=["rmin_mm", "ratio"], columns="strength_ratio", values="g")
    return t.div(t[10.0], axis=0)


# --- the peaks ------------------------------------------------------------------------------------------

def triaxial_probe() -> pd.DataFrame:
    """The table of docs/cbm-on-yade.md, "What moves the triaxial peaks" (its one home)."""
    text = (ROOT / "docs" / "cbm-on-yade.md").read_text()
    block = text.split("## What moves the triaxial peaks", 1)[1].split("\n## ", 1)[0]
    rows = [[float(x) for x in line.strip("| ").split(" | ")]
            for line in block.splitlines() if re.match(r"^\| [0-9.]+ \| [0-9.]+ \|", line)]
    return pd.DataFrame(rows, columns=["ratio", "mu", "fc", "s1_1", "s1_6", "s1_over_fc", "n_phi"])


def shear_by_ratio() -> pd.DataFrame:
    """Plan G's Mohr-Coulomb fits (direct shear, normal stress 1-3 MPa) at sigma_cn 20 and 30 MPa."""
    d = pd.read_csv(PLANS / "G" / "mohr_coulomb.csv")
    d["r"] = d.tau_cs_MPa / d.sigma_cn_MPa
    return d[d.sigma_cn_MPa.isin([20.0, 30.0])][["sigma_cn_MPa", "r", "c_MPa", "tan_phi", "r2"]]


# --- the seed -------------------------------------------------------------------------------------------

def seeded(r: float, tables, mu: float = 1.7, peaks=(41e6, 56e6)) -> dict:
    """The seeded Jacobian's strength-ratio and mu entries at ratio r (table 3's coefficients)."""
    lab = {"sigma_t": 6e6, "fc": 40e6, "E": 6e9, "nu": 0.3,
           "triaxial": [{"confining": 1e6, "peak": peaks[0]}, {"confining": 6e6, "peak": peaks[1]}]}
    tg = L.targets(lab, ("fc", "triaxial", "sigma_t"))
    micro = {"sigma_cn": 20e6, "tau_cs": 20e6 * r, "E_c": 10e9, "kk": 3.5, "mu": mu}
    act = L.levers(micro, triaxial=True)
    coefs = {"b_s": 1.23, "c_s": 0.121, "d_s": 0.509}  # YADE's table 13 (table 3's model)
    J = L.seed_jacobian(micro, tg, act, coefs, tables)
    j = {lv.name: k for k, lv in enumerate(act)}
    return {t.name: (float(J[i, j["strength_ratio"]]), float(J[i, j["mu"]])) for i, t in enumerate(tg)}


def seed_range(a: float, b: float, tables) -> tuple[float, float, float]:
    """The seed's d ln(fc/sigma_t)/d ln ratio on [a, b]: at the segment's middle (geometric), min and max."""
    xs = np.exp(np.linspace(math.log(a), math.log(b), 41)[1:-1])
    v = [seeded(x, tables)["fc"][0] - seeded(x, tables)["sigma_t"][0] for x in xs]
    return float(v[len(v) // 2]), float(min(v)), float(max(v))


# --- the relation the calibration reads -----------------------------------------------------------------

def relation(profile: str):
    """Per GRID ratio: fc/sigma_cn and sigma_t/sigma_cn over their values at SATURATED, and fc/sigma_t's
    factor.  Smoke: the Brazilian and UCS pairs of table 3's model (seed means); fast: fc from plan C (seed 1),
    sigma_t from smoke's pairs (fast has no Brazilian run below ratio 2)."""
    st = seed_means(sigma_t_smoke())
    xs, ys = fc_curve(True) if profile == "fast" else (list(st.index), list(st.fc))
    fc_ref, st_ref = loglog(xs, ys, SATURATED), loglog(st.index, st.sigma_t, SATURATED)
    out = []
    for r in GRID:
        f = loglog(xs, ys, r) / fc_ref
        s = loglog(st.index, st.sigma_t, r) / st_ref
        out.append({"profile": profile, "strength_ratio": r, "fc_factor": round(f, 4), "sigma_t_factor": round(s, 4),
                     "fc_over_sigma_t_factor": round(f / s, 4),
                     "fc_from": "plan C, fast" if profile == "fast" else "Brazilian-UCS pairs, smoke",
                     "sigma_t_from": "Brazilian-UCS pairs, smoke"})
    return out


def fmt(x: float) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{x:+.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--curve", type=Path, help="write the relation (both profiles) to this CSV")
    a = ap.parse_args(argv)
    yade, paper = lookup.load("yade"), lookup.load("paper")  # what tables: auto gives at smoke and fast
    fcs = {p: fc_curve(p == "fast") for p in ("smoke", "fast")}
    st = sigma_t_smoke()
    stm = seed_means(st)

    print("## 1. sigma_t, fc and fc/sigma_t of table 3's model (sigma_cn 20 MPa, smoke, Brazilian and UCS)\n")
    print("| tau_cs/sigma_cn | sigma_t seed 1 / 2 MPa | fc seed 1 / 2 MPa | fc/sigma_t seed 1 / 2 | fc/sigma_t of the means |")
    print("| --- | --- | --- | --- | --- |")
    for r, g in st.groupby("ratio"):
        s = " / ".join(f"{v:.2f}" for v in g.sigma_t)
        f = " / ".join(f"{v:.2f}" for v in g.fc)
        q = " / ".join(f"{v:.2f}" for v in g.fc / g.sigma_t)
        m = stm.loc[r]
        print(f"| {r:g} | {s} | {f} | {q} | {m.fc / m.sigma_t:.2f} |")
    fast = pd.read_csv(DATA / "strength-ratio-fast.csv")
    fast = fast[fast.bond_range == 0.0]
    print(f"\nfast (the map, ratio 2 only): sigma_t {' / '.join(f'{v:.2f}' for v in fast.sigma_t_MPa)} MPa, "
          f"fc {' / '.join(f'{v:.2f}' for v in fast.fc_MPa)} MPa, fc/sigma_t "
          f"{' / '.join(f'{v:.2f}' for v in fast.fc_over_sigma_t)}")

    br = br_ratio_factors()
    print("\nPlan BR (Brazilian, 52 geometries, kk 3.5, smoke): sigma_t/sigma_cn over its value at ratio 10")
    print("| tau_cs/sigma_cn | median | quartiles | min-max |")
    print("| --- | --- | --- | --- |")
    for r in br.columns:
        c = br[r].dropna()
        print(f"| {r:.3g} | {c.median():.3f} | {c.quantile(.25):.3f}-{c.quantile(.75):.3f} | {c.min():.3f}-{c.max():.3f} |")

    print("\n## 2. d ln(property)/d ln(tau_cs/sigma_cn) at a fixed sigma_cn, measured and seeded\n")
    print("Measured: chords between the ratios (pairs: the seed means above; plan C: median fc/sigma_cn over")
    print("sigma_cn, seed 1; fast has no Brazilian run below ratio 2: its fc/sigma_t takes smoke's sigma_t). Seeded: the")
    print("entries of seed_jacobian (fc: fc_ratio_slope; sigma_t: 0), at the segment's middle (min-max over it),")
    print("with the tables tables: auto reads (smoke: yade; fast: paper).\n")
    print("| segment | fc smoke (pairs) | fc smoke (plan C) | fc fast (plan C) | sigma_t smoke | fc/sigma_t smoke | "
          "fc/sigma_t fast | seed fc/sigma_t smoke | seed fc/sigma_t fast |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    def fpa(x): return loglog(stm.index, stm.fc, x)
    def fsm(x): return loglog(*fcs["smoke"], x)
    def ffa(x): return loglog(*fcs["fast"], x)
    def stf(x): return loglog(stm.index, stm.sigma_t, x)
    for a_, b_ in zip(GRID[:-1], GRID[1:]):
        s_pa, s_sm, s_fa, s_t = slope(fpa, a_, b_), slope(fsm, a_, b_), slope(ffa, a_, b_), slope(stf, a_, b_)
        sy, sp = seed_range(a_, b_, yade), seed_range(a_, b_, paper)
        print(f"| {a_:g}-{b_:g} | {fmt(s_pa)} | {fmt(s_sm)} | {fmt(s_fa)} | {fmt(s_t)} | {fmt(s_pa - s_t)} | "
              f"{fmt(s_fa - s_t)} | {fmt(sy[0])} ({sy[1]:.2f}-{sy[2]:.2f}) | {fmt(sp[0])} ({sp[1]:.2f}-{sp[2]:.2f}) |")

    d = plan_d_slopes()
    print("\nPlan D (smoke, UCS, sigma_cn 20 MPa): d ln fc/d ln ratio per kk over the geometries holding both ratios")
    print("| kk | 0.5-1: median (min-max) | 1-2: median (min-max) |")
    print("| --- | --- | --- |")
    for kk, g in d.groupby(level="kk"):
        cells = []
        for col in ("0.5-1", "1-2"):
            c = g[col].dropna()
            cells.append(f"{c.median():.2f} ({c.min():.2f}-{c.max():.2f}), {len(c)} geometries")
        print(f"| {kk:g} | {cells[0]} | {cells[1]} |")
    allc = {col: d[col].dropna() for col in d}
    print(f"| all | {allc['0.5-1'].median():.2f} | {allc['1-2'].median():.2f} |")

    print("\n## 3. The peaks and mu (smoke)\n")
    tp = triaxial_probe()
    print("Triaxial probe (kk 2, Rmin 0.2 mm, Rmax/Rmin 2, sigma_cn 30 MPa, three seeds): chords in the ratio at mu 0.6 / 1.7,")
    print("and d ln/d ln mu from 0.6 to 1.7 at each ratio; seeded: the triaxial rows of seed_jacobian (yade tables)")
    print("| segment or ratio | fc | sigma1 at 1 MPa | sigma1 at 6 MPa | N_phi | seed: 1 MPa / 6 MPa peak |")
    print("| --- | --- | --- | --- | --- | --- |")
    rs = sorted(set(tp.ratio))
    for a_, b_ in zip(rs[:-1], rs[1:]):
        cells = []
        for k in ("fc", "s1_1", "s1_6", "n_phi"):
            v = [math.log(tp[(tp.ratio == b_) & (tp.mu == m)][k].iloc[0] / tp[(tp.ratio == a_) & (tp.mu == m)][k].iloc[0])
                 / math.log(b_ / a_) for m in (0.6, 1.7)]
            cells.append(f"{v[0]:+.2f} / {v[1]:+.2f}")
        mid = math.sqrt(a_ * b_)
        sd = seeded(mid, yade)
        print(f"| ratio {a_:g}-{b_:g} | " + " | ".join(cells)
              + f" | {sd['triaxial@1MPa'][0]:+.2f} / {sd['triaxial@6MPa'][0]:+.2f} |")
    for r in rs:
        lo, hi = tp[(tp.ratio == r) & (tp.mu == 0.6)].iloc[0], tp[(tp.ratio == r) & (tp.mu == 1.7)].iloc[0]
        v = [math.log(hi[k] / lo[k]) / math.log(1.7 / 0.6) for k in ("fc", "s1_1", "s1_6", "n_phi")]
        sd = seeded(r, yade, mu=1.0)
        print(f"| mu 0.6-1.7 at ratio {r:g} | " + " | ".join(f"{x:+.2f}" for x in v)
              + f" | {sd['triaxial@1MPa'][1]:+.2f} / {sd['triaxial@6MPa'][1]:+.2f} |")

    m = pd.read_csv(DATA / "stability-matrix.csv")
    m = m[m.bond_range == 0.0]
    def cell(case, test):
        v = m[(m.case == case) & (m.test == test) & (m.seed == 1)].value_MPa
        return float(v.iloc[0])
    print("\nHard-case matrix (table 3's model, seed 1): biaxial peak at 1 MPa and UCS")
    for case, x in (("tau/sigma=0.25, gamma=0", 0.25), ("gamma=0", 2.0), ("tau/sigma=10, gamma=0", 10.0)):
        print(f"  ratio {x:g}: sigma1(1 MPa) {cell(case, 'biaxial'):.2f}, fc {cell(case, 'ucs'):.2f} MPa")
    for case, x in (("mu=0, gamma=0", 0.0), ("gamma=0", 1.7), ("mu=5, gamma=0", 5.0)):
        print(f"  mu {x:g}: sigma1(1 MPa) {cell(case, 'biaxial'):.2f}, fc {cell(case, 'ucs'):.2f} MPa")
    e = plan("E")
    print("Plan E (UCS over mu, ratio 2.5): d ln fc/d ln mu from 0.1 to 5 per geometry: " + ", ".join(
        f"{g.rmin_mm.iloc[0]:g}/{g.ratio.iloc[0]:g} {math.log(g.fc_MPa.iloc[-1] / g.fc_MPa.iloc[0]) / math.log(50):+.3f}"
        for _, g in e.sort_values("mu").groupby(["rmin_mm", "ratio"])))
    h = pd.read_csv(PLANS / "H" / "mohr_coulomb.csv")
    print("Plan H (direct shear over mu, ratio 2.5): tan phi " + ", ".join(f"{r.tan_phi:.3f} at mu {r.mu:g}" for r in h.itertuples()))
    g = shear_by_ratio()
    print("Plan G (direct shear, normal stress 1-3 MPa): c MPa / tan phi against the ratio")
    for sc, sub in g.groupby("sigma_cn_MPa"):
        print(f"  sigma_cn {sc:g} MPa: " + ", ".join(f"{r.r:.2g}: {r.c_MPa:.1f} / {r.tan_phi:.2f}" for r in sub.itertuples()))

    print("\n## 4. The relation fc/sigma_t against the ratio (over its value at ratio 3)\n")
    rel = {p: relation(p) for p in ("smoke", "fast")}
    print("| tau_cs/sigma_cn | " + " | ".join(f"{p}: fc x, sigma_t x, fc/sigma_t x" for p in rel) + " |")
    print("| --- | --- | --- |")
    for k, r in enumerate(GRID):
        print(f"| {r:g} | " + " | ".join(f"{rel[p][k]['fc_factor']:.3f}, {rel[p][k]['sigma_t_factor']:.3f}, "
                                        f"{rel[p][k]['fc_over_sigma_t_factor']:.3f}" for p in rel) + " |")
    if a.curve:
        a.curve.parent.mkdir(parents=True, exist_ok=True)
        rows = rel["smoke"] + rel["fast"]
        with a.curve.open("w", newline="") as f:
            w = csv.DictWriter(f, list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        print(f"\nwrote {a.curve}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
