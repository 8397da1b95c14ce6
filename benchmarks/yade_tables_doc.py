"""Regenerate the measured blocks of docs/yade-tables.md from tables/yade (no simulation).

    python -m benchmarks.yade_tables_doc [--doc docs/yade-tables.md]

Blocks between `<!-- NAME:begin -->` and `<!-- NAME:end -->`: `plans` (runs per plan from
tables/yade/plans/<PLAN>/results.csv.gz), `compare` (`slt compare paper yade`), `kdkb` (K_D/K_B on the
cells both of YADE's table 4 coefficients hold) and `hu` (h_U against table 6's ranges). The prose around
them is written by hand from these numbers.
"""

from __future__ import annotations

import argparse
import re
import statistics
from pathlib import Path

import pandas as pd

from benchmarks.report import _table
from slt_cli.compare import compare, table6
from slt_cli.plans.definitions import expand_plan

ROOT = Path(__file__).resolve().parents[1]
PLANS = ("C", "BR", "H", "D", "A", "G", "B", "F", "E", "I")
TABLE_OF = {"C": "7", "BR": "4 (K_B)", "H": "13", "D": "8, 10, 11", "A": "4 (K_D)", "G": "12", "B": "5",
            "F": "9", "E": "no table (figure 12(a) only)", "I": "no table (c and tan φ vs kk, figures only)"}
# why runs of a plan are missing, where the reason is known and measured (docs/cbm-on-yade.md, genesis)
WHY_MISSING = {"BR": "the Rmax/Rmin = 1 packings at Rmin 0.1, 0.15, 0.2, 0.3 mm do not jam at porosity 0.16 "
                     "without genesis friction; 0.25, 0.35, 0.4 mm did"}


def _g(v) -> str:
    return f"{v:.3g}".replace("-", "−")


def _range(lo, hi) -> str:
    return _g(lo) if _g(lo) == _g(hi) else f"{_g(lo)}–{_g(hi)}"


def plans_block(tables: Path) -> list[str]:
    rows = []
    for plan in PLANS:
        path = tables / "plans" / plan / "results.csv.gz"
        if not path.exists():
            rows.append([plan, len(expand_plan(plan, profile="smoke")), "—", "not run", "—", TABLE_OF[plan]])
            continue
        frame = pd.read_csv(path)
        ok = int((frame["status"] == "ok").sum())
        bad = len(frame) - ok
        note = "—" if not bad else f"{bad} missing" + (f" ({WHY_MISSING[plan]})" if plan in WHY_MISSING else "")
        rows.append([plan, len(frame), ok, note, _cells(tables, plan), TABLE_OF[plan]])
    return _table(["plan", "runs", "ok", "not ok / missing", "cells", "table"], rows)


def _cells(tables: Path, plan: str) -> str:
    n = 0
    for path in sorted(tables.glob("table*.csv")):
        frame = pd.read_csv(path)
        n += int((frame["plan"] == plan).sum()) if "plan" in frame else 0
    return str(n) if n else "—"


def compare_block(doc: dict) -> list[str]:
    rows = []
    for s in sorted(doc["summary"], key=lambda s: (int(s["table"]), s["coefficient"])):
        theory = "—" if s["theory_lo"] is None else f"{_g(s['theory_lo'])}–{_g(s['theory_hi'])}"
        rel = "—" if s["median_rel_diff"] is None else f"{s['median_rel_diff'] * 100:+.1f}%".replace("-", "−")
        dif = "—" if s["median_diff"] is None else f"{s['median_diff']:+.3g}".replace("-", "−")
        inth = ("—" if s["left_in_theory"] is None else
                f"{s['left_in_theory']}/{s['left_cells']}, {s['right_in_theory']}/{s['right_cells']}")
        rows.append([s["coefficient"], s["table"], f"{s['left_cells']} / {s['right_cells']} / {s['common_cells']}",
                     _range(s["left_min"], s["left_max"]), _range(s["right_min"], s["right_max"]), theory, rel,
                     dif, inth])
    return _table(["coefficient", "table", "cells paper / yade / both", "paper range", "YADE range",
                   "theory (t. 6)", "median rel. diff.", "median diff.", "in theory: paper, YADE"], rows)


def kdkb_block(tables: Path) -> str:
    t4 = pd.read_csv(tables / "table04.csv")
    kb = t4[t4.coefficient == "K_B"].set_index(["rmin_mm", "ratio"])["value"]
    kd = t4[t4.coefficient == "K_D"].set_index(["rmin_mm", "ratio"])["value"]
    both = sorted(set(kb.index) & set(kd.index))
    r = [kd[c] / kb[c] for c in both]
    return (f"on the {len(both)} cells both coefficients hold: median {statistics.median(r):.2f}, "
            f"range {min(r):.2f}–{max(r):.2f}, {sum(1 for x in r if 1.8 <= x <= 2.2)} within 1.8–2.2")


def hu_block(tables: Path) -> str:
    t6 = table6()["h_U"]  # table 6's ranges have one home (tables/paper/ranges, slt_cli.theory)
    fit, theory = (t6["paper_fit_lo"], t6["paper_fit_hi"]), (t6["theory_lo"], t6["theory_hi"])
    t = pd.read_csv(tables / "table11.csv")
    h = t[t.coefficient == "h_U"]["value"]
    lo = t[t.coefficient == "h_U"].loc[h.idxmin()]
    in_fit = int(((h >= fit[0]) & (h <= fit[1])).sum())
    in_th = int(((h >= theory[0]) & (h <= theory[1])).sum())
    return (f"YADE's {len(h)} cells span {h.min():.2f}–{h.max():.2f} (median {h.median():.2f}); {in_fit} of "
            f"{len(h)} lie in {fit[0]:g}–{fit[1]:g}, {in_th} in {theory[0]:.3g}–{theory[1]:.3g} (the lowest, "
            f"{h.min():.2f}, at Rmin {lo.rmin_mm:g} mm, Rmax/Rmin {lo.ratio:g}, τcs/σcn {lo.strength_ratio:g})")


def replace_block(text: str, name: str, body: str) -> str:
    pattern = re.compile(rf"(<!-- {name}:begin -->)(.*?)(<!-- {name}:end -->)", re.S)
    if not pattern.search(text):
        raise SystemExit(f"docs: no block {name!r}")
    sep = "\n" if "\n" in body else ""
    return pattern.sub(lambda m: m.group(1) + sep + body + sep + m.group(3), text)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--doc", type=Path, default=ROOT / "docs" / "yade-tables.md")
    ap.add_argument("--tables", type=Path, default=ROOT / "tables" / "yade")
    args = ap.parse_args(argv)
    text = args.doc.read_text()
    cmp = compare("paper", str(args.tables))
    text = replace_block(text, "plans", "\n".join(plans_block(args.tables)))
    text = replace_block(text, "compare", "\n".join(compare_block(cmp)))
    text = replace_block(text, "kdkb", kdkb_block(args.tables))
    text = replace_block(text, "hu", hu_block(args.tables))
    args.doc.write_text(text)
    print(f"wrote {args.doc}")


if __name__ == "__main__":
    main()
