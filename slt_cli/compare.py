"""Two coefficient table sets side by side (e.g. tables/paper and tables/yade), with table 6's ranges.

Cells are matched on (coefficient, Rmin, Rmax/Rmin, strength ratio or its bin).  Table 6's theoretical
ranges (theta 30-45 deg) come from ``slt_cli.theory.table6()`` (``{coefficient: (lo, hi)}``, computed
from the unit's closed forms); the paper's printed table 6 (``tables/paper/ranges/table06.csv``) gives
the printed theoretical and fitted ranges shown beside them.  Reads table sets as ``lookup`` does.
"""

from __future__ import annotations

import math

from . import theory
from .errors import TableError
from .paths import PAPER_TABLE6

KEYS = ["coefficient", "rmin_mm", "ratio", "strength_ratio", "strength_ratio_lo", "strength_ratio_hi"]
TABLE6 = PAPER_TABLE6


def load_set(name_or_path) -> tuple[str, "object"]:
    """A table set as one DataFrame (coefficient files only), named as the user gave it."""
    import pandas as pd

    from .paths import table_set

    text = str(name_or_path)
    folder = table_set(text)
    if not folder.is_dir():
        hint = " (`slt fit SPEC` writes ./tables/yade)" if text == "yade" else ""
        raise TableError(f"table set {text!r}: no such folder {folder}{hint}; give 'paper', 'yade' or a folder")
    frames = []
    for path in sorted(folder.glob("*.csv")):
        f = pd.read_csv(path, dtype={"table": str, "coefficient": str, "source": str})
        if "coefficient" not in f.columns:
            continue  # reference data (table 14)
        missing = [k for k in KEYS + ["value"] if k not in f.columns]
        if missing:
            raise TableError(f"{path}: missing column(s) {', '.join(missing)}")
        frames.append(f.assign(file=path.name))
    if not frames:
        raise TableError(f"table set {text!r}: no coefficient tables (*.csv with a coefficient column) in {folder}")
    frame = pd.concat(frames, ignore_index=True)
    frame = frame[frame["value"].notna()]
    for k in KEYS[1:]:
        frame[k] = frame[k].astype(float).round(6)
    return text, frame


def table6() -> dict[str, dict]:
    """coefficient -> theory_lo, theory_hi, paper_fit_lo, paper_fit_hi, source."""
    import pandas as pd

    rows = {r.coefficient: {"theory_lo": float(r.theory_lo), "theory_hi": float(r.theory_hi),
                            "printed_theory_lo": float(r.theory_lo), "printed_theory_hi": float(r.theory_hi),
                            "paper_fit_lo": float(r.paper_fit_lo), "paper_fit_hi": float(r.paper_fit_hi),
                            "theory_source": r.source}
            for r in pd.read_csv(TABLE6).itertuples()}
    for coef, (lo, hi) in theory.table6().items():  # the closed forms' ranges win over the printed ones
        rows.setdefault(coef, {}).update(theory_lo=float(lo), theory_hi=float(hi),
                                         theory_source="slt_cli.theory.table6()")
    return rows


def _none(v):
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else v


def compare(left, right) -> dict:
    """Cells side by side, and a summary per coefficient."""
    import pandas as pd

    lname, lf = load_set(left)
    rname, rf = load_set(right)
    t6 = table6()
    cols = KEYS + ["value", "r2"] + (["n_runs"] if "n_runs" in rf.columns else [])
    lsel = lf[[c for c in cols if c in lf.columns] + ["table"]]
    rsel = rf[[c for c in cols if c in rf.columns] + ["table"]]
    merged = pd.merge(lsel, rsel, on=KEYS, how="outer", suffixes=("_left", "_right"))
    merged = merged.sort_values(KEYS, na_position="first")
    cells = []
    for r in merged.to_dict("records"):
        a, b = _none(r.get("value_left")), _none(r.get("value_right"))
        rng = t6.get(r["coefficient"], {})
        lo, hi = rng.get("theory_lo"), rng.get("theory_hi")
        cell = {k: _none(r[k]) for k in KEYS}
        cell.update(table=_none(r.get("table_left")) or _none(r.get("table_right")),
                    left=a, right=b, left_r2=_none(r.get("r2_left")), right_r2=_none(r.get("r2_right")),
                    right_n_runs=_none(r.get("n_runs")) if "n_runs" in r else None,
                    diff=None if a is None or b is None else b - a,
                    rel_diff=None if a is None or b is None or a == 0 else (b - a) / abs(a),
                    theory_lo=lo, theory_hi=hi,
                    left_in_theory=None if a is None or lo is None else bool(lo <= a <= hi),
                    right_in_theory=None if b is None or lo is None else bool(lo <= b <= hi))
        cells.append(cell)
    summary = []
    for coef in sorted({c["coefficient"] for c in cells}):
        cs = [c for c in cells if c["coefficient"] == coef]
        lv = [c["left"] for c in cs if c["left"] is not None]
        rv = [c["right"] for c in cs if c["right"] is not None]
        both = [c["rel_diff"] for c in cs if c["rel_diff"] is not None]
        rng = t6.get(coef, {})
        summary.append({
            "coefficient": coef, "table": cs[0]["table"],
            "left_cells": len(lv), "right_cells": len(rv), "common_cells": len(both),
            "left_min": min(lv, default=None), "left_max": max(lv, default=None),
            "right_min": min(rv, default=None), "right_max": max(rv, default=None),
            "median_rel_diff": float(sorted(both)[len(both) // 2]) if both else None,
            "median_diff": _median([c["diff"] for c in cs if c["diff"] is not None]),
            # cells of each side inside table 6's theoretical range (None: no range for this coefficient)
            "left_in_theory": _count(c["left_in_theory"] for c in cs),
            "right_in_theory": _count(c["right_in_theory"] for c in cs),
            "theory_lo": rng.get("theory_lo"), "theory_hi": rng.get("theory_hi"),
            "printed_theory_lo": rng.get("printed_theory_lo"), "printed_theory_hi": rng.get("printed_theory_hi"),
            "paper_fit_lo": rng.get("paper_fit_lo"), "paper_fit_hi": rng.get("paper_fit_hi"),
            "theory_source": rng.get("theory_source"),
        })
    return {"left": lname, "right": rname, "summary": summary, "cells": cells}


def _median(values) -> float | None:
    import statistics

    return float(statistics.median(values)) if values else None


def _count(flags) -> int | None:
    flags = [f for f in flags if f is not None]
    return sum(flags) if flags else None


def _f(v, spec="{:.4g}") -> str:
    return "—" if v is None else spec.format(v)


def _in(n, total) -> str:
    return "—" if n is None else f"{n}/{total}"


def _rng(lo, hi) -> str:
    return "—" if lo is None else f"{lo:.3g}–{hi:.3g}"


def render(doc: dict, cells: bool = True) -> str:
    """Plain-text report: the summary per coefficient, then (optionally) every cell."""
    left, right = doc["left"], doc["right"]
    lines = [f"{'coef':<12} {'table':>5} {'cells L/R/both':>15} {left + ' range':>18} {right + ' range':>18} "
             f"{'theory (t.6)':>13} {'paper fit (t.6)':>15} {'med. rel':>9} {'in t.6: L | R'}"]
    for s in doc["summary"]:
        lines.append(f"{s['coefficient']:<12} {str(s['table'] or ''):>5} "
                     f"{s['left_cells']:>5}/{s['right_cells']}/{s['common_cells']:<5} "
                     f"{_rng(s['left_min'], s['left_max']):>18} {_rng(s['right_min'], s['right_max']):>18} "
                     f"{_rng(s['theory_lo'], s['theory_hi']):>13} {_rng(s['paper_fit_lo'], s['paper_fit_hi']):>15} "
                     f"{_f(s['median_rel_diff'], '{:+.1%}'):>9} "
                     f"{_in(s['left_in_theory'], s['left_cells'])} | {_in(s['right_in_theory'], s['right_cells'])}")
    if cells:
        lines.append("")
        lines.append(f"{'coef':<12} {'Rmin':>5} {'ratio':>5} {'s.r.':>9} {left:>10} {right:>10} "
                     f"{'rel':>8} {'R2 ' + right:>9} {'n':>4}  theory")
        for c in doc["cells"]:
            sr = (_f(c["strength_ratio"], "{:g}") if c["strength_ratio"] is not None else
                  (f"{c['strength_ratio_lo']:g}-{c['strength_ratio_hi']:g}"
                   if c["strength_ratio_lo"] is not None else "—"))
            flag = {True: "in", False: "out", None: ""}[c["right_in_theory"]]
            lines.append(f"{c['coefficient']:<12} {_f(c['rmin_mm'], '{:g}'):>5} {_f(c['ratio'], '{:g}'):>5} "
                         f"{sr:>9} {_f(c['left']):>10} {_f(c['right']):>10} {_f(c['rel_diff'], '{:+.1%}'):>8} "
                         f"{_f(c['right_r2'], '{:.3f}'):>9} {_f(c['right_n_runs'], '{:.0f}'):>4}  "
                         f"{_rng(c['theory_lo'], c['theory_hi'])} {flag}")
    return "\n".join(lines)
