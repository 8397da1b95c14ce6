"""The regressions of section 2.3: plan results in, coefficient cells (tables 4-13 layout) out.

Every fit works on the runs whose status is ``ok`` and whose output is finite, and reports its R^2 and
the number of runs behind it.  Coefficient forms are fitted on the normalized quantity the paper's
equation makes linear or explicit in kk (e.g. K_D = sigma_t/(sigma_cn RR) = a_D + b_D/(kk+1)), so R^2
measures the kk (or mu) dependence, not the trivial scaling with the bond strength; the straight
lines through the origin (K_D, K_B, K_E) are fitted on the raw values.  R^2 is the usual centred one,
1 - SS_res/SS_tot.  A fit that lacks data is skipped with a note, never an error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import equations as eq
from ..files import atomic
from ..lookup import Cell
from . import provenance

# Strength-ratio bins of tables 7 and 12 (tau_cs/sigma_cn); [1, 1] gives only a + b.
BINS = [(0.25, 0.428), (0.5, 0.714), (1.0, 1.0), (1.4, 2.0), (2.33, 5.0), (6.0, 14.0)]
BIN_TOL = 0.005           # 0.4286 (30/70) belongs to 0.25-0.428 as printed
EQ13_MAX_RATIO = 1.0      # plan D: eq. 13 (shear branch) at tau_cs/sigma_cn <= 1, eq. 12 above (table 8)
GEOMETRY = ["rmin_mm", "ratio"]


def _cell(table: str, coefficient: str, value, r2, n_runs: int, plan: str, equation: str,
          rmin_mm=None, ratio=None, strength_ratio=None, **bins) -> Cell:
    """A fitted cell, as lookup reads cells (lookup.Cell), with its fit's R^2 and run count."""
    return Cell(table=table, coefficient=coefficient, value=float(value), r2=float(r2), n_runs=int(n_runs),
                plan=plan, equation=equation, rmin_mm=rmin_mm, ratio=ratio, strength_ratio=strength_ratio,
                **bins)


@dataclass
class FitResult:
    plan: str
    cells: list[Cell] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)       # skipped fits, one line each
    extra: dict = field(default_factory=dict)             # per-plan tables (e.g. Mohr-Coulomb per pair)
    provenance: dict = field(default_factory=dict)        # profile and seeds of the ok runs (every row)


# --- numerics -----------------------------------------------------------------------------------

def linear(X, y) -> tuple[np.ndarray, float]:
    """Least squares y = X @ coef (no implicit intercept): coef and R^2."""
    X = np.atleast_2d(np.asarray(X, float))
    if X.shape[0] != len(y):
        X = X.T
    coef, *_ = np.linalg.lstsq(X, np.asarray(y, float), rcond=None)
    return coef, eq.r_squared(y, X @ coef)


def curve(f, x, y, p0, bounds=(-np.inf, np.inf)) -> tuple[np.ndarray, float]:
    from scipy.optimize import curve_fit

    popt, _ = curve_fit(f, np.asarray(x, float), np.asarray(y, float), p0=p0, bounds=bounds, maxfev=20000)
    return popt, eq.r_squared(y, f(np.asarray(x, float), *popt))


def _ok(frame, column: str):
    sel = (frame["status"] == "ok") & np.isfinite(frame[column].astype(float))
    return frame[sel]


def _rr(ratio):
    return eq.rr(np.asarray(ratio, float))


def _geo_label(rmin, ratio, sr=None) -> str:
    text = f"Rmin {rmin:g} mm, ratio {ratio:g}"
    return text + (f", strength ratio {sr:g}" if sr is not None else "")


def _enough(result: FitResult, n: int, need: int, what: str) -> bool:
    if n >= need:
        return True
    result.notes.append(f"plan {result.plan}: skipped {what}: {n} ok runs, needs {need}")
    return False


def _distinct(values) -> int:
    return len(set(np.round(np.asarray(values, float), 9)))


# --- plans A, BR, F: lines through the origin per geometry ---------------------------------------

def _through_origin(frame, plan, table, coef, y_col, x_of, equation) -> FitResult:
    res = FitResult(plan)
    for (rmin, ratio), g in frame.groupby(GEOMETRY, sort=True):
        g = _ok(g, y_col)
        x = x_of(g)
        if not _enough(res, _distinct(x), 2, f"{coef} at {_geo_label(rmin, ratio)} (distinct x)"):
            continue
        (k,), r2 = linear(np.asarray(x)[:, None], g[y_col].to_numpy(float))
        res.cells.append(_cell(table, coef, float(k), r2, len(g), plan, equation, rmin, ratio))
    return res


def fit_A(frame) -> FitResult:
    return _through_origin(frame, "A", "table04", "K_D", "sigma_t_MPa",
                           lambda g: g["sigma_cn_MPa"] * _rr(g["ratio"]), "9")


def fit_BR(frame) -> FitResult:
    return _through_origin(frame, "BR", "table04", "K_B", "sigma_t_MPa",
                           lambda g: g["sigma_cn_MPa"] * _rr(g["ratio"]), "11")


def fit_F(frame) -> FitResult:
    return _through_origin(frame, "F", "table09", "K_E", "E_GPa",
                           lambda g: g["E_c_GPa"] * _rr(g["ratio"]), "16")


# --- plan B: eqs. 9 and 10 per geometry ----------------------------------------------------------

def fit_B(frame) -> FitResult:
    res = FitResult("B")
    for (rmin, ratio), g in frame.groupby(GEOMETRY, sort=True):
        g = _ok(g, "sigma_t_MPa")
        kk = g["kk"].to_numpy(float)
        RR = eq.rr(ratio)
        if not _enough(res, _distinct(kk), 3, f"eqs. 9, 10 at {_geo_label(rmin, ratio)} (distinct kk)"):
            continue
        k9 = g["sigma_t_MPa"].to_numpy(float) / (g["sigma_cn_MPa"].to_numpy(float) * RR)
        (a, b), r2 = linear(np.column_stack([np.ones_like(kk), 1.0 / (kk + 1.0)]), k9)
        res.cells += [_cell("table05", "a_D", a, r2, len(g), "B", "9", rmin, ratio),
                      _cell("table05", "b_D", b, r2, len(g), "B", "9", rmin, ratio)]
        k10 = g["sigma_t_MPa"].to_numpy(float) / (g["sigma_cn_MPa"].to_numpy(float) * (1 - RR))
        try:
            (c, d), r2 = curve(eq.eq10_k, kk, k10, p0=(0.7, 1.0),
                               bounds=([1e-3, -kk.min() + 1e-3], [10.0, 100.0]))
        except (RuntimeError, ValueError) as err:
            res.notes.append(f"plan B: eq. 10 at {_geo_label(rmin, ratio)} did not converge ({err})")
            continue
        res.cells += [_cell("table05", "c_D", c, r2, len(g), "B", "10", rmin, ratio),
                      _cell("table05", "d_D", d, r2, len(g), "B", "10", rmin, ratio)]
    return res


# --- plans C and G: z = a*sigma_cn + b*tau_cs per strength-ratio bin -----------------------------

def _bins(frame, y_col, plan, table, names, equation, res: FitResult) -> None:
    sr = frame["tau_cs_MPa"].to_numpy(float) / frame["sigma_cn_MPa"].to_numpy(float)
    for lo, hi in BINS:
        g = frame[(sr >= lo - BIN_TOL) & (sr <= hi + BIN_TOL)]
        x, t, y = (g[c].to_numpy(float) for c in ("sigma_cn_MPa", "tau_cs_MPa", y_col))
        n_runs = int(g["n_runs"].sum()) if "n_runs" in g else len(g)
        where = dict(strength_ratio_lo=lo, strength_ratio_hi=hi)
        if lo == hi:
            if not _enough(res, len(g), 2, f"a + b at strength ratio {lo:g}"):
                continue
            (k,), r2 = linear(x[:, None], y)
            res.cells.append(_cell(table, f"a_plus_b_{names}", k, r2, n_runs, plan, equation, **where))
            continue
        if not _enough(res, len(g), 3, f"a, b at strength ratio {lo:g}-{hi:g}"):
            continue
        (a, b), r2 = linear(np.column_stack([x, t]), y)
        res.cells += [_cell(table, f"a_{names}", a, r2, n_runs, plan, equation, **where),
                      _cell(table, f"b_{names}", b, r2, n_runs, plan, equation, **where)]


def fit_C(frame) -> FitResult:
    res = FitResult("C")
    _bins(_ok(frame, "fc_MPa"), "fc_MPa", "C", "table07", "fc", "fc = a*sigma_cn + b*tau_cs", res)
    return res


def shear_envelopes(frame, by: list[str]):
    """Mohr-Coulomb c, tan(phi) per group of runs that differ only in normal stress."""
    import pandas as pd

    data = _ok(frame, "tau_peak_MPa")
    rows = []
    for key, g in data.groupby(by, sort=True):
        key = key if isinstance(key, tuple) else (key,)
        sn = g["normal_stress_MPa"].to_numpy(float)
        row = dict(zip(by, key), n_runs=len(g), n_normal_stresses=_distinct(sn))
        if row["n_normal_stresses"] >= 2:
            c, tanphi, r2 = eq.mohr_coulomb(sn, g["tau_peak_MPa"].to_numpy(float))
            row.update(c_MPa=c, tan_phi=tanphi, phi_deg=math.degrees(math.atan(tanphi)), r2=r2)
        rows.append(row)
    cols = by + ["n_runs", "n_normal_stresses", "c_MPa", "tan_phi", "phi_deg", "r2"]
    return pd.DataFrame(rows, columns=cols)


def fit_G(frame) -> FitResult:
    res = FitResult("G")
    env = shear_envelopes(frame, GEOMETRY + ["sigma_cn_MPa", "tau_cs_MPa", "kk", "mu"])
    res.extra["mohr_coulomb"] = env
    for _, r in env[env["c_MPa"].isna()].iterrows():
        res.notes.append(f"plan G: no cohesion at sigma_cn {r.sigma_cn_MPa:g}, tau_cs {r.tau_cs_MPa:g} MPa: "
                         f"{int(r.n_normal_stresses)} normal stress(es) with ok runs, needs 2")
    good = env.dropna(subset=["c_MPa"]).assign(status="ok")
    _bins(good, "c_MPa", "G", "table12", "c", "c = sigma_cn*(a + b*tau_cs/sigma_cn)", res)
    return res


# --- plan D: eqs. 12/13 (fc), 16 (E), 19 (nu) ----------------------------------------------------

def fit_D(frame) -> FitResult:
    res = FitResult("D")
    for (rmin, ratio, sr), g in frame.groupby(GEOMETRY + ["strength_ratio"], sort=True):
        g = _ok(g, "fc_MPa")
        kk = g["kk"].to_numpy(float)
        RR = eq.rr(ratio)
        label = _geo_label(rmin, ratio, sr)
        fc = g["fc_MPa"].to_numpy(float)
        if sr <= EQ13_MAX_RATIO + 1e-9:
            if not _enough(res, _distinct(kk), 3, f"eq. 13 at {label} (distinct kk)"):
                continue
            ks = fc / (g["tau_cs_MPa"].to_numpy(float) * RR)
            (c, d), r2 = linear(np.column_stack([np.ones_like(kk), kk + 1.0]), ks)
            res.cells += [_cell("table08", "c_U", c, r2, len(g), "D", "13", rmin, ratio, sr),
                          _cell("table08", "d_U", d, r2, len(g), "D", "13", rmin, ratio, sr)]
        else:
            use = kk > 1.0  # eq. 12 has its pole at kk = 1
            if not _enough(res, _distinct(kk[use]), 3, f"eq. 12 at {label} (distinct kk > 1)"):
                continue
            kn = fc[use] / (g["sigma_cn_MPa"].to_numpy(float)[use] * (1 - RR))
            (a, b), r2 = linear(np.column_stack([np.ones(use.sum()), 1.0 / (kk[use] - 1.0)]), kn)
            res.cells += [_cell("table08", "a_U", a, r2, int(use.sum()), "D", "12", rmin, ratio, sr),
                          _cell("table08", "b_U", b, r2, int(use.sum()), "D", "12", rmin, ratio, sr)]

    for (rmin, ratio), g in frame.groupby(GEOMETRY, sort=True):
        g = _ok(g, "E_GPa")
        kk = g["kk"].to_numpy(float)
        if not _enough(res, _distinct(kk), 4, f"eq. 16 at {_geo_label(rmin, ratio)} (distinct kk)"):
            continue
        y = g["E_GPa"].to_numpy(float) / (2.0 * g["E_c_GPa"].to_numpy(float) * eq.rr(ratio))
        try:
            (e, f, gg), r2 = curve(eq.eq16_shape, kk, y, p0=(0.4, 2.5, 2.5),
                                   bounds=([-10.0, -100.0, -kk.min() + 1e-3], [10.0, 100.0, 100.0]))
        except (RuntimeError, ValueError) as err:
            res.notes.append(f"plan D: eq. 16 at {_geo_label(rmin, ratio)} did not converge ({err})")
            continue
        res.cells += [_cell("table10", n, v, r2, len(g), "D", "16", rmin, ratio)
                      for n, v in (("e_U", e), ("f_U", f), ("g_U", gg))]

    for (rmin, ratio, sr), g in frame.groupby(GEOMETRY + ["strength_ratio"], sort=True):
        g = _ok(g, "nu")
        kk = g["kk"].to_numpy(float)
        if not _enough(res, _distinct(kk), 2, f"eq. 19 at {_geo_label(rmin, ratio, sr)} (distinct kk)"):
            continue
        try:
            (h,), r2 = curve(eq.eq19, kk, g["nu"].to_numpy(float), p0=(2.0,), bounds=([0.0], [50.0]))
        except (RuntimeError, ValueError) as err:
            res.notes.append(f"plan D: eq. 19 at {_geo_label(rmin, ratio, sr)} did not converge ({err})")
            continue
        res.cells.append(_cell("table11", "h_U", h, r2, len(g), "D", "19", rmin, ratio, sr))
    return res


# --- plan H: eq. 26 per geometry; plans E and I: no regression -----------------------------------

def fit_H(frame) -> FitResult:
    res = FitResult("H")
    env = shear_envelopes(frame, GEOMETRY + ["mu", "kk", "sigma_cn_MPa", "tau_cs_MPa"])
    res.extra["mohr_coulomb"] = env
    good = env.dropna(subset=["tan_phi"])
    for (rmin, ratio), g in good.groupby(GEOMETRY, sort=True):
        mu = g["mu"].to_numpy(float)
        if not _enough(res, _distinct(mu), 4, f"eq. 26 at {_geo_label(rmin, ratio)} (mu with c, phi)"):
            continue
        try:
            # bounds keep the three poorly separable parameters in the paper's order of magnitude
            # (table 13: b 0.65-0.81, c 0.11-0.92, d 0.42-2.31); with 7 mu values and noisy phi
            # they trade off freely otherwise
            (b, c, d), r2 = curve(eq.eq26, mu, g["tan_phi"].to_numpy(float), p0=(0.7, 0.5, 1.0),
                                  bounds=([0.0, -5.0, -mu.min() + 1e-3], [5.0, 5.0, 20.0]))
        except (RuntimeError, ValueError) as err:
            res.notes.append(f"plan H: eq. 26 at {_geo_label(rmin, ratio)} did not converge ({err})")
            continue
        n = int(g["n_runs"].sum())
        res.cells += [_cell("table13", nm, v, r2, n, "H", "26", rmin, ratio)
                      for nm, v in (("b_s", b), ("c_s", c), ("d_s", d))]
    return res


def fit_I(frame) -> FitResult:
    res = FitResult("I")
    res.extra["mohr_coulomb"] = shear_envelopes(frame, GEOMETRY + ["kk", "mu", "sigma_cn_MPa", "tau_cs_MPa"])
    res.notes.append("plan I: no regression in the paper (c and tan(phi) vs kk); "
                     "wrote mohr_coulomb.csv and figures only")
    return res


def fit_E(frame) -> FitResult:
    res = FitResult("E")
    res.notes.append("plan E: no regression in the paper (figure 12(a), fc vs mu); figures only")
    return res


FITS = {"A": fit_A, "BR": fit_BR, "B": fit_B, "C": fit_C, "D": fit_D, "E": fit_E, "F": fit_F,
        "G": fit_G, "H": fit_H, "I": fit_I}


def fit_plan(plan: str, frame) -> FitResult:
    """Run the plan's regressions on its results table (as results.consolidate writes it)."""
    if len(frame) == 0:
        return FitResult(plan, notes=[f"plan {plan}: no runs in the results table"])
    n_ok = int((frame["status"] == "ok").sum()) if "status" in frame else 0
    if n_ok == 0:
        return FitResult(plan, notes=[f"plan {plan}: none of its {len(frame)} runs is ok; nothing to fit"])
    try:
        result = FITS[plan](frame)
    except KeyError as err:  # a column the table lacks: say which, do not crash the other plans
        return FitResult(plan, notes=[f"plan {plan}: results table lacks column {err}; skipped"])
    result.provenance = provenance.of_results(frame)
    return result


# --- writing tables/yade ------------------------------------------------------------------------

TABLE_COLUMNS = ["table", "coefficient", "rmin_mm", "ratio", "strength_ratio", "strength_ratio_lo",
                 "strength_ratio_hi", "equation", "plan", "value", "r2", "source", "n_runs",
                 "profile", "seeds", "date", "commit"]   # provenance of every fitted row
EQUATIONS = {"table07": "fc = a*sigma_cn + b*tau_cs", "table12": "c = sigma_cn*(a + b*tau_cs/sigma_cn)"}


def _cell_row(cell: Cell, source: str, prov: dict) -> dict:
    def num(v):
        return "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{float(v):.6g}"
    return {"table": str(int(cell.table.removeprefix("table"))), "coefficient": cell.coefficient,
            "rmin_mm": num(cell.rmin_mm), "ratio": num(cell.ratio),
            "strength_ratio": num(cell.strength_ratio), "strength_ratio_lo": num(cell.strength_ratio_lo),
            "strength_ratio_hi": num(cell.strength_ratio_hi),
            "equation": EQUATIONS.get(cell.table, cell.equation), "plan": cell.plan,
            "value": f"{cell.value:.6g}", "r2": f"{cell.r2:.4f}", "n_runs": str(cell.n_runs),
            "source": source, **prov}


def write_tables(results: list[FitResult], to_dir, today: str | None = None,
                 commit: str | None = None) -> dict[str, int]:
    """Write the cells to <to_dir>/tableNN.csv in tables/paper's layout plus provenance (n_runs,
    profile, seeds, date, commit).

    A file's rows from plans fitted now are replaced; rows of other plans are kept (table 4 holds
    plan A's K_D and plan BR's K_B, fitted by separate calls).  Returns file name -> rows written now.
    """
    import csv
    import datetime
    from pathlib import Path

    today = today or datetime.date.today().isoformat()
    commit = commit or provenance.code_commit()
    to_dir = Path(to_dir)
    to_dir.mkdir(parents=True, exist_ok=True)
    fitted = {r.plan for r in results}
    by_file: dict[str, list[dict]] = {}
    for r in results:
        prov = {"profile": r.provenance.get("profile", ""), "seeds": r.provenance.get("seeds", ""),
                "date": today, "commit": commit}
        for cell in r.cells:
            by_file.setdefault(f"{cell.table}.csv", []).append(
                _cell_row(cell, f"plan {r.plan}, slt fit, {today}", prov))
    written = {}
    for name, rows in sorted(by_file.items()):
        path = to_dir / name
        kept = []
        if path.exists():
            with path.open(newline="", encoding="utf-8") as fh:
                kept = [row for row in csv.DictReader(fh) if row.get("plan") not in fitted]
        with atomic(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=TABLE_COLUMNS, extrasaction="ignore")
            w.writeheader()
            w.writerows(kept + rows)
        written[name] = len(rows)
    return written
