"""The hard-case matrix: bond ranges x the five lab tests x seeds at smoke, plus the other levers' extremes,
every run with the default numerics.  Resumable: runs are found by their keys in --out, never rerun.

    .venv/bin/python benchmarks/stability_matrix.py --out slt-out/stability --csv docs/data/stability-matrix.csv \\
        --markdown docs/stability.md [--workers 1] [--quick]

Writes one CSV row per run (the case, its test, seed, status, reason, the test's macro values, ejected
disks, wall time) and the tables of docs/stability.md from it.  The rows of --csv that are ok are kept as
they are (the committed record; the run folders of another machine need not be here): only the cases the
CSV lacks, or that failed there, run.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from slt_cli.engine import runner, scenes  # noqa: E402
from slt_cli.engine.parse import macro_properties  # noqa: E402
from slt_cli.engine.series import read_result  # noqa: E402

BASE = {"sigma_cn": 20e6, "tau_cs": 40e6}  # table 3's model otherwise (scenes.MICRO_DEFAULTS)
GAMMAS = (0.0, 0.5, 1.0, 1.5, 2.0)
TESTS = ("tension", "brazilian", "ucs", "shear", "biaxial")
SEEDS = (1, 2)
# the other levers at the ends of their ranges, at gamma 0 (every test) and 1.0 (the UCS)
EXTREMES = {"kk=1": {"kk": 1.0}, "kk=10": {"kk": 10.0}, "mu=0": {"mu": 0.0}, "mu=5": {"mu": 5.0},
            "tau/sigma=0.25": {"tau_cs": 5e6}, "tau/sigma=10": {"tau_cs": 200e6}}
EXTREME_GAMMAS = (0.0, 1.0)  # at gamma 1.0 the UCS only
LOADING = {"biaxial": {"confining": 1e6}, "shear": {"normal_stress": 1e6}}
VALUE = {"tension": "sigma_t", "brazilian": "sigma_t", "ucs": "fc", "shear": "tau_peak", "biaxial": "sigma1_peak"}
COLUMNS = ["case", "bond_range", "test", "seed", "status", "reason", "value_MPa", "E_GPa", "nu", "coordination",
           "ejected", "steps", "wall_s"]


def cases(quick: bool = False):
    """(case name, micro, test, seed) of the matrix; quick: the subset `make test` holds."""
    if quick:
        yield from ((f"gamma={g:g}", dict(BASE, bond_range=g), "ucs", 1) for g in (1.0, 2.0))
        return
    for g in GAMMAS:
        for t in TESTS:
            for s in SEEDS:
                yield f"gamma={g:g}", dict(BASE, bond_range=g), t, s
    for name, change in EXTREMES.items():
        for g in EXTREME_GAMMAS:
            for t in TESTS if g == 0 else ("ucs",):
                yield f"{name}, gamma={g:g}", dict(BASE, bond_range=g, **change), t, 1


def run_case(micro: dict, test: str, seed: int, out: Path, profile: str = "smoke") -> dict:
    """One run of the matrix (cached by its key) as a CSV row."""
    m = {k: v for k, v in micro.items() if k != "bond_range" or v > 0}
    spec = scenes.test_spec(test, m, LOADING.get(test, {}), profile=profile, seed=seed)
    res = runner.run_one(spec, out, timeout=3600)
    row = {"bond_range": micro.get("bond_range", 0.0), "test": test, "seed": seed, "status": res.status,
           "reason": getattr(res, "reason", "") or ""}
    if res.ok:
        p = macro_properties(res.path)
        attrs = read_result(res.path)["attrs"]
        row.update(value_MPa=p[VALUE[test]] / 1e6, E_GPa=p.get("E", math.nan) / 1e9, nu=p.get("nu", math.nan),
                   coordination=p["coordination"], ejected=int(attrs.get("ejected", 0)), steps=p["steps"],
                   wall_s=p["wall_time"])
    return row


def finite_ok(row: dict) -> bool:
    return row["status"] == "ok" and all(math.isfinite(float(row[k])) for k in ("value_MPa", "coordination"))


def markdown(rows: list[dict]) -> str:
    """The matrix as tables: per case and test, the values of each seed (or the reason a run failed)."""
    by = {}
    for r in rows:
        by.setdefault(r["case"], {}).setdefault(r["test"], []).append(r)
    lines = ["| case | " + " | ".join(TESTS) + " | E GPa (UCS) | ejected disks | wall s |",
             "| --- |" + " --- |" * (len(TESTS) + 3)]
    for case, tests in by.items():
        cells, ej, wall, e = [], 0, 0.0, ""
        for t in TESTS:
            got = tests.get(t, [])
            cells.append(" / ".join(f"{float(r['value_MPa']):.1f}" if finite_ok(r) else f"FAILED ({r['reason'][:60]})"
                                    for r in got) or "—")
            ej += sum(int(r.get("ejected") or 0) for r in got)
            wall += sum(float(r.get("wall_s") or 0) for r in got)
            if t == "ucs":
                e = " / ".join(f"{float(r['E_GPa']):.1f}" for r in got if finite_ok(r))
        lines.append(f"| {case} | " + " | ".join(cells) + f" | {e} | {ej} | {wall:.0f} |")
    n_ok = sum(finite_ok(r) for r in rows)
    return "\n".join(lines) + f"\n\n{n_ok} of {len(rows)} runs ok with finite results.\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("slt-out/stability"))
    ap.add_argument("--csv", type=Path, default=Path("docs/data/stability-matrix.csv"))
    ap.add_argument("--markdown", type=Path, default=None, help="write the table into this file")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args(argv)
    todo = list(cases(a.quick))
    kept = {}
    if a.csv.exists():
        with a.csv.open() as f:
            kept = {(r["case"], r["test"], int(r["seed"])): r for r in csv.DictReader(f) if r["status"] == "ok"}
    rows = []

    def one(c):
        name, micro, test, seed = c
        if (name, test, seed) in kept:
            return kept[(name, test, seed)]
        row = {"case": name, **run_case(micro, test, seed, a.out)}
        print(f"{name} {test} seed {seed}: {row['status']} {row.get('value_MPa', '')} {row['reason'][:80]}",
              flush=True)
        return row

    a.csv.parent.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(a.workers) as ex:
        for row in ex.map(one, todo):
            rows.append(row)
            with a.csv.open("w", newline="") as f:  # rewritten after every run: a partial matrix is kept
                w = csv.DictWriter(f, COLUMNS, extrasaction="ignore")
                w.writeheader()
                w.writerows(rows)
    text = markdown(rows)
    print(text)
    if a.markdown:
        a.markdown.write_text(a.markdown.read_text().split("<!-- matrix -->")[0] + "<!-- matrix -->\n" + text
                              if a.markdown.exists() else "<!-- matrix -->\n" + text)
    return 0 if all(finite_ok(r) for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
