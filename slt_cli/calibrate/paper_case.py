"""The paper's worked example (section 4, table 14): recognise it and compare our numbers with the paper's.

The lab row and the three parameter sets are read from tables/paper/table14.csv.  The step-5 coefficient
estimates are printed only in the text of section 4, so they are kept here.
"""

from __future__ import annotations

import csv
import math
from functools import lru_cache

from ..inputs import CalibrationInput
from ..paths import PAPER_TABLES
from .analytic import AnalyticResult, rr, sigma_cn_eq12, tau_cs_eq13

# Section 4 step 5 (text, not a table): the coefficients the paper "estimated" from table 8.
STEP5_COEFFICIENTS = {"a_U": 1.635, "b_U": 1.448, "c_U": 3.095, "d_U": 0.257}
STEP2_H_U = 1.927  # mean of table 11's 1.871 and 1.983

_SCALE = {"MPa": 1e6, "GPa": 1e9, "mm": 1e-3, "-": 1.0}


@lru_cache(maxsize=1)
def table14() -> dict[str, dict[str, dict]]:
    """{row: {quantity: {"value": SI float, "error_pct": float|None}}} from table14.csv."""
    out: dict[str, dict[str, dict]] = {}
    with (PAPER_TABLES / "table14.csv").open(newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            err = row.get("error_pct") or ""
            out.setdefault(row["row"], {})[row["quantity"]] = {
                "value": float(row["value"]) * _SCALE[row["unit"]],
                "error_pct": float(err) if err else None,
            }
    return out


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-6)


def is_paper_sandstone(inp: CalibrationInput) -> bool:
    """True when the input is table 14's sandstone with the paper's particles (Rmin 0.2 mm, ratio 2)."""
    lab = table14()["sandstone"]
    set1 = table14()["set1"]
    return (_close(inp.lab.brazilian_tensile_strength, lab["sigma_t"]["value"])
            and _close(inp.lab.ucs, lab["ucs"]["value"])
            and _close(inp.lab.youngs_modulus, lab["E"]["value"])
            and _close(inp.lab.poisson_ratio, lab["nu"]["value"])
            and _close(inp.particles.rmin, set1["rmin"]["value"])
            and _close(inp.particles.ratio, set1["ratio"]["value"]))


def _row(quantity: str, ours: float | None, paper: float) -> dict:
    rel = None if ours is None else ours / paper - 1.0
    return {"quantity": quantity, "ours": ours, "paper": paper, "rel_diff": rel}


def compare(inp: CalibrationInput, result: AnalyticResult) -> dict:
    """Our step 2-5 numbers beside the paper's (SI), with the relative difference ours/paper - 1."""
    t = table14()
    s1, s2, s3 = result.candidate("set1"), result.candidate("set2"), result.candidate("brazilian")
    rows = [
        _row("kk", result.kk, t["set1"]["kk"]["value"]),
        _row("E_c", result.E_c, t["set1"]["E_c"]["value"]),
        _row("mu", result.mu, t["set1"]["mu"]["value"]),
        _row("set1.sigma_cn", s1 and s1.sigma_cn, t["set1"]["sigma_cn"]["value"]),
        _row("set1.tau_cs", s1 and s1.tau_cs, t["set1"]["tau_cs"]["value"]),
        _row("set2.tau_cs", s2 and s2.tau_cs, t["set2"]["tau_cs"]["value"]),
        _row("set2.sigma_cn", s2 and s2.sigma_cn, t["set2"]["sigma_cn"]["value"]),
        _row("set3.sigma_cn (judgement)", None, t["set3"]["sigma_cn"]["value"]),
        _row("set3.tau_cs (judgement)", None, t["set3"]["tau_cs"]["value"]),
    ]
    # The paper's own step-5 coefficients put through the same equations: separates "which coefficients"
    # from "which arithmetic" in the difference.
    RR, fc, kk = rr(inp.particles.ratio), inp.lab.ucs, result.kk
    c = STEP5_COEFFICIENTS
    with_paper_coefs = {
        "set1.sigma_cn": sigma_cn_eq12(fc, RR, kk, c["a_U"], c["b_U"]),
        "set2.tau_cs": tau_cs_eq13(fc, RR, kk, c["c_U"], c["d_U"]),
    }
    implied_fc = {
        "set1": fc * t["set1"]["sigma_cn"]["value"] / with_paper_coefs["set1.sigma_cn"],
        "set2": fc * t["set2"]["tau_cs"]["value"] / with_paper_coefs["set2.tau_cs"],
    }
    ours_coefs = {}
    for name, keys in (("set1", ("a_U", "b_U")), ("set2", ("c_U", "d_U"))):
        prov = result.provenance.get(name, {}).get("coefficients", {})
        for k in keys:
            if k in prov:
                ours_coefs[k] = prov[k]["value"]
    notes = [
        "Steps 2-3 reproduce the paper (kk, E_c).",
        "Step 5: with the paper's own coefficient estimates (a_U 1.635, b_U 1.448, c_U 3.095, d_U 0.257) "
        f"eqs. 12 and 13 give sigma_cn {with_paper_coefs['set1.sigma_cn'] / 1e6:.3f} MPa and tau_cs "
        f"{with_paper_coefs['set2.tau_cs'] / 1e6:.3f} MPa; the paper prints 34.896 and 51.235 MPa, both "
        f"{(t['set1']['sigma_cn']['value'] / with_paper_coefs['set1.sigma_cn'] - 1) * 100:.1f}% higher, "
        f"as if fc were {implied_fc['set1'] / 1e6:.2f} MPa instead of {fc / 1e6:g} MPa "
        "(docs/paper-errata.md).",
        "Step 5, eq. 13: table 8 interpolated linearly in Rmin (0.1 and 0.3 mm rows, strength ratio 1, "
        f"ratio 2) gives c_U {ours_coefs.get('c_U', float('nan')):.4f} and d_U "
        f"{ours_coefs.get('d_U', float('nan')):.3f}, not the paper's 3.095 and 0.257; no pair of table 8 "
        "cells reproduces d_U 0.257, so set2 differs by more than the 4.3%.",
        "Set 3 (sigma_cn 45, tau_cs 90 MPa) came from the paper's judgement after simulating sets 1 and 2, "
        "not from a formula.",
    ]
    if s3 is not None:
        notes.append(
            f"Eq. 11 with table 4's K_B gives sigma_cn {s3.sigma_cn / 1e6:.3f} MPa, far below all three "
            "paper sets: the paper's simulated Brazilian strengths imply K_B = 0.41-0.44 at ratio 2, about half "
            "of table 4's 0.817 (docs/paper-errata.md).")
    return {"rows": rows, "with_paper_coefficients": with_paper_coefs, "implied_fc": implied_fc,
            "paper_coefficients": dict(STEP5_COEFFICIENTS, h_U=STEP2_H_U), "notes": notes}


# --- the verified mode: table 14's simulated rows beside ours ----------------------------------

def _triaxial_rows(row: dict) -> list[tuple[float, float, float | None]]:
    out = []
    for q, cell in row.items():
        if q.startswith("triaxial_peak_confining_") and q.endswith("MPa"):
            c = float(q[len("triaxial_peak_confining_"):-3]) * 1e6
            err = cell["error_pct"]
            out.append((c, cell["value"], None if err is None else err / 100.0))
    return sorted(out)


def table14_sets() -> dict:
    """The paper's sets 1-3: micro-parameters, simulated values, errors (fractions), triaxial (SI)."""
    t = table14()
    out = {}
    for name in ("set1", "set2", "set3"):
        r = t[name]
        out[name] = {
            "micro": {k: r[k]["value"] for k in ("rmin", "ratio", "sigma_cn", "tau_cs", "kk", "E_c", "mu")},
            "simulated": {"sigma_t": r["sigma_t"]["value"], "fc": r["ucs"]["value"], "E": r["E"]["value"],
                          "nu": r["nu"]["value"]},
            "errors": {q: r[col]["error_pct"] / 100.0 for q, col in
                       (("sigma_t", "sigma_t"), ("fc", "ucs"), ("E", "E"), ("nu", "nu"))},
            "triaxial": _triaxial_rows(r),
        }
    return out


def verified_comparison(doc: dict) -> dict:
    """The paper's table 14 and notes comparing our verified calibration (report object) with it."""
    sets = table14_sets()
    notes = []
    fin = doc.get("final")
    if fin:
        m, p3 = fin["micro"], sets["set3"]["micro"]
        notes.append(
            f"Our final set {fin['set']}: sigma_cn {m['sigma_cn'] / 1e6:.2f} MPa, tau_cs {m['tau_cs'] / 1e6:.2f} MPa, "
            f"E_c {m['E_c'] / 1e9:.3f} GPa; the paper's set 3 (judgement): 45 / 90 MPa, 14.165 GPa "
            f"({(m['sigma_cn'] / p3['sigma_cn'] - 1) * 100:+.1f}%, {(m['tau_cs'] / p3['tau_cs'] - 1) * 100:+.1f}%, "
            f"{(m['E_c'] / p3['E_c'] - 1) * 100:+.1f}%).")
    notes.append("The paper's rule applied to its own set 1 or set 2 results gives sigma_cn = 34.896 x 5.99/4.77 "
                 "= 43.8 MPa or 51.235 x 5.99/6.96 = 44.1 MPa, tau_cs = 2 sigma_cn: within 3% of its set 3.")
    notes.append("The paper's values are PFC2D results (50 mm specimens); ours are YADE disks at the profile "
                 "shown above, so the model's constants (e.g. K_B) need not be the same.")
    return {"table14": sets, "notes": notes}
