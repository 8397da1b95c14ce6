"""The dry run's estimate of plans A..I + BR at the fast profile on 2 workers (issue 11, item 3).

    .venv/bin/python benchmarks/plan_costs.py [--markdown docs/benchmarks.md] [--workers 2]

What `slt run-plan A..I,BR --profile fast --dry-run --json` reports as estimate_s for an empty output
folder, per plan and for all of them (plans share runs), with the per-run costs it used: the reference
runs measured by `make bench` (slt_cli/engine/costs.py, REFERENCE_COST) scaled to each run by N·L/Rmin.
No simulation is run.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

TARGET_S = 8 * 3600.0
# Measured once on the smoke campaign's finished runs (/work/campaign/smoke, 2026-12-15 06:20 UTC; its
# result files hold every run's series): what the other levers of issue 11 would give
NOTES = (
    "The cost law checked against the smoke campaign's measured disk-steps (n_disks × steps of every finished "
    "run), per plan, measured / predicted: A 1.02, B 1.11, C 0.99, D 0.88, E 0.96, F 0.95, G 1.22, H 1.02, "
    "I 1.10 (RATIO_FACTOR in; N·L/Rmin alone gave D 0.71, F 0.80): the estimate carries about that uncertainty.",
    "Stop rules (post-peak drop to 0.7 of the peak now), replayed on the smoke campaign's series: stopping at "
    "0.8 would save 2.6% of the steps of tension (469 runs, no peak changed), 5.4% of UCS (473 runs, one "
    "peak −1.7%), 6.6% of shear (134 runs, none changed), 7.6% of Brazilian (260 runs, 12 peaks changed, "
    "worst −23%); at fast the tails are short (peak to stop: tension 4%, Brazilian 8%, UCS 18%, shear 9% "
    "of the steps) and a 0.8 stop saves 0–5%: not taken.",
    "Elastic-only runs: no plan needs only E and ν (plan F feeds table 9 with E, and figure 12(b) with fc). "
    "Shared packings: already shared (144 packings for 1 356 runs, one per geometry and seed).",
)


def estimates(workers: int, profile: str = "fast") -> dict:
    """plan -> the dry run's estimate dict (estimate_s, cost_basis, ...) for an empty folder; 'all'."""
    from slt_cli.commands import run_plan as rp
    from slt_cli.plans import definitions

    out = {}
    with tempfile.TemporaryDirectory(prefix="slt-plan-costs-") as empty:
        for name in (*definitions.PLAN_NAMES, "all"):
            spec = "A..I,BR" if name == "all" else name
            rows = rp.plan_table(rp.expand_spec(spec, profile=profile, seed=1), Path(empty))
            est = rp.estimate(rows, Path(empty), workers)
            out[name] = {**est, "runs": len(rp.distinct(rows))}
    return out


def what_if(ratios: dict, workers: int, profile: str = "fast") -> float:
    """estimate_s of A..I,BR at profile if every run of kind k at rate x1 cost ratios[k] times what the
    dry run charges it (a measured lever: e.g. rate x2's CPU over rate x1's), packings unchanged."""
    from slt_cli.commands import run_plan as rp
    from slt_cli.engine import costs

    with tempfile.TemporaryDirectory(prefix="slt-plan-costs-") as empty:
        rows = rp.distinct(rp.plan_table(rp.expand_spec("A..I,BR", profile=profile, seed=1), Path(empty)))
        model = costs.CostModel.from_out_dir(Path(empty))
        # a run already at another rate (a plan's own numerics) keeps its cost
        runs = [model.run_cost(r["planned"].spec)[0]
                * (ratios.get(r["kind"], 1.0) if r["planned"].spec["numerics"]["rate_factor"] == 1.0 else 1.0)
                for r in rows]
        packs = {r["packing_key"]: model.packing_cost(r["packing_spec"], profile)[0] for r in rows if r["packing_key"]}
    return costs.plan_seconds(runs, list(packs.values()), workers)


def levers(data: dict, workers: int) -> list[str]:
    """The rate lever measured per test (accuracy.py's fast seed-1 rows): what rate x2 costs and adds
    in error against rate -> 0, and the estimate with it on the tests where it would apply."""
    from benchmarks import accuracy

    tab = accuracy.table(data)
    out = ["", "A cheaper rate, measured (fast, seed 1): rate ×2's CPU over rate ×1's, its error against rate → 0 "
           "beside the default's, and the fast seed scatter it has to be read against; then the estimate if every "
           "run of those tests ran at rate ×2 (extrapolated with that CPU ratio).", "",
           "| test | CPU ×2 / ×1 | error ×1 | error ×2 | fast seed sd |", "| --- | --- | --- | --- | --- |"]
    ratios = {}
    for test in accuracy.TESTS:
        t = tab[test]
        r1, r2 = accuracy.pick(t["rows"], "fast", 1, 1.0), accuracy.pick(t["rows"], "fast", 1, 2.0)
        cr = accuracy.cost_ratio(t["rows"], "fast", 2.0)
        if cr:
            ratios[test] = cr
        mean, sd, n = accuracy.seed_scatter(t["rows"], "fast")
        out.append(f"| {test} | {cr:.2f} | " if cr else f"| {test} | n/a | ")
        out[-1] += (f"{accuracy._pct(r1['error']) if r1 else 'n/a'} | {accuracy._pct(r2['error']) if r2 else 'n/a'} | "
                    f"{f'{100 * sd / mean:.1f}% (n = {n})' if sd else 'n/a'} |")
    if ratios:
        for kinds in (("brazilian",), ("brazilian", "ucs"), tuple(ratios)):
            sel = {k: v for k, v in ratios.items() if k in kinds}
            out.append(f"- if the rate-×1 runs of {', '.join(sel)} also ran at rate ×2 (not done: the figure shows "
                       f"it adds bias): estimate {what_if(sel, workers) / 3600:.1f} h on {workers} workers "
                       "(extrapolated)")
    return out


def references(data: dict) -> list[str]:
    """REFERENCE_COST and RATE_COST (the dry run's constants) beside this bench folder's measurements of
    the same runs: a difference says the constants need updating (by hand, in slt_cli/engine/costs.py)."""
    from benchmarks import accuracy
    from slt_cli.engine import costs

    out = ["", "The dry run's constants against this benchmark folder's runs (CPU s, fast, seed 1):", "",
           "| test | rate × | REFERENCE_COST / RATE_COST | measured here |", "| --- | --- | --- | --- |"]
    tab = accuracy.table(data)
    for test in accuracy.TESTS:
        for rate in (1.0, 0.5, 2.0):
            const = (costs.REFERENCE_COST.get(test, {}).get("fast") if rate == 1.0
                     else costs.RATE_COST.get(test, {}).get("fast", {}).get(rate))
            r = accuracy.pick(tab[test]["rows"], "fast", 1, rate)
            if const or r:
                out.append(f"| {test} | {rate:g} | {const if const else 'n/a'} | "
                           f"{accuracy._num(r['cpu_s']) if r else 'n/a'} |")
    return out


def markdown(est: dict, workers: int) -> list[str]:
    from slt_cli.engine import costs
    from slt_cli.units import fmt_duration

    total = est["all"]["estimate_s"]
    refs = ", ".join(f"{k} {v['fast']:.1f} s" for k, v in sorted(costs.REFERENCE_COST.items()) if "fast" in v)
    out = ["## 9. Plans A–I + BR at the fast profile: the dry run's estimate (extrapolated from measured runs)", "",
           f"`slt run-plan A..I,BR --profile fast --dry-run --json` on an empty folder (`benchmarks/plan_costs.py`): "
           f"each run costs its kind's reference run at the fast profile (`REFERENCE_COST` in "
           f"slt_cli/engine/costs.py, CPU seconds measured one run at a time by `benchmarks/accuracy.py`: "
           f"{refs or 'none yet'}) scaled by its N·L/Rmin; packings scale per disk from the measured reference packing "
           f"(`REFERENCE_PACKING`); "
           f"packings first, then tests, on {workers} workers.", "",
           "| plan | distinct runs | estimate on 2 workers | per run (mean) |", "| --- | --- | --- | --- |"]
    for name, e in est.items():
        basis = "; ".join(f"{k} {v['seconds']:.0f} s ({v['from']})" for k, v in sorted(e["cost_basis"].items())
                          if not k.startswith("packing"))
        label = "**A..I,BR**" if name == "all" else name
        out.append(f"| {label} | {e['runs']} | {fmt_duration(e['estimate_s'])} ({e['estimate_s']:.0f} s) | {basis} |")
    verdict = "met" if total <= TARGET_S else "not met"
    out += ["", f"All plans (runs shared between plans counted once): estimate_s = {total:.0f} s = "
            f"{total / 3600:.2f} h on {workers} workers; target ≤ 8 h: **{verdict}**.", ""]
    return out + [f"- {n}" for n in NOTES]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dir", type=Path, default=ROOT / "slt-out" / "bench", help="make bench's folder (the rate lever)")
    ap.add_argument("--markdown", type=Path, default=None, help="put the section into this file")
    args = ap.parse_args(argv)
    est = estimates(args.workers)
    lines = markdown(est, args.workers)
    bench = args.dir / "measurements.json"
    if bench.exists():
        import json
        data = json.loads(bench.read_text())
        lines += levers(data, args.workers) + references(data)
    from benchmarks.sections import publish
    return publish(lines, args.markdown, "plan_costs")


if __name__ == "__main__":
    sys.exit(main())
