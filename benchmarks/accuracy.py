"""Accuracy against CPU time for all five tests (issue 11, item 1): the runs and their table.

    .venv/bin/python benchmarks/accuracy.py [--dir slt-out/bench] [--phases A,B,...] [--report-only]
        [--markdown docs/benchmarks.md] [--figure docs/figures/accuracy_vs_time.png]

Each test (table 3's micro-parameters; shear at 2 MPa normal stress, biaxial at 2 MPa confinement) is
run across the profiles (smoke, fast; paper in phase P), seeds (1-3 at smoke and at fast), the loading
rate (rate factor 2, 1 and 1/2: 50, 100 and 200 wave transits to the estimated peak) and the time-step
safety (0.5, 0.7 = default, 1.0). One run at a time, each in a process of its own
(benchmarks/measure_one.py through benchmarks/run.py's Bench), so its CPU time is its own; every
finished run is recorded in DIR/measurements.json and never run again (the phases can be stopped and
resumed, and run in the order that makes a partial matrix most useful).

Reference per test and profile: that profile's seed-1 run extrapolated to rate -> 0 from rate x1 and
x1/2 (linear in the rate: v0 = 2 v(1/2) - v(1)). The rows of a profile are read against its own
reference (error = value / reference - 1), so a row's error is what its numerics cost (rate, dt), and
the seed scatter (sample standard deviation over seeds, at the default numerics) is what a profile's
single run must be read against. The paper profile (phase P, seed 1 at the default rate only, where
it was affordable) is compared with the fast reference: the specimen-size effect.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

TESTS = ("tension", "brazilian", "ucs", "shear", "biaxial")
from slt_cli.engine.costs import REFERENCE_LOADING as LOADING  # noqa: E402 - the reference runs' loading
VALUE = {"tension": "sigma_t", "brazilian": "sigma_t", "ucs": "fc", "shear": "tau_peak",
         "biaxial": "peak_deviator"}
LABEL = {"tension": "σt", "brazilian": "σt (Brazilian)", "ucs": "fc", "shear": "τ peak at σn 2 MPa",
         "biaxial": "σ1−σ3 peak at σ3 2 MPa"}
DEFAULT_DT = 0.7
# phase -> (profile, seed, rate_factor, dt_safety) jobs, each for every test; in the order in which a
# partial matrix is most useful (the default order A,B,D,C,E,F): the default and its rate -> 0 reference
# first (the quasi-static bias), the smoke matrix, the cheaper rate, the fast seeds, then the
# time-step safety
PHASES = {
    "A": [("fast", 1, 1.0, DEFAULT_DT), ("fast", 1, 0.5, DEFAULT_DT)],
    "B": [("smoke", s, r, DEFAULT_DT) for s in (1, 2, 3) for r in (1.0, 0.5)],
    "C": [("fast", s, 1.0, DEFAULT_DT) for s in (2, 3)],
    "D": [("fast", 1, 2.0, DEFAULT_DT)] + [("smoke", s, 2.0, DEFAULT_DT) for s in (1, 2, 3)],
    "E": [("smoke", 1, 1.0, dt) for dt in (0.5, 1.0)] + [("fast", 1, 1.0, 1.0)],
    "F": [("fast", 1, 1.0, 0.5)],
    "P": [("paper", 1, 1.0, DEFAULT_DT)],
}


def job_spec(test: str, profile: str, seed: int, rate: float, dt_safety: float) -> dict:
    from slt_cli.engine import scenes

    numerics = {}
    if rate != 1.0:
        numerics["rate_factor"] = rate
    if dt_safety != DEFAULT_DT:
        numerics["dt_safety"] = dt_safety
    return scenes.test_spec(test, loading=dict(LOADING.get(test, {})), profile=profile, seed=seed,
                            numerics=numerics or None)


def jobs(phases: str, tests=TESTS) -> list[tuple]:
    return [(t, *job) for ph in phases.split(",") if ph.strip() for job in PHASES[ph.strip()] for t in tests]


def _ident(r: dict) -> tuple:
    return (r["test"], r["profile"], r["seed"], r["rate_factor"], r["dt_safety"])


def measure(bench_dir: Path, phases: str, timeout: float | None, tests=TESTS) -> None:
    measure_jobs(bench_dir, jobs(phases, tests), timeout)


def measure_jobs(bench_dir: Path, todo, timeout: float | None) -> None:
    """Run each (test, profile, seed, rate, dt) not measured yet and record it in accuracy_all."""
    from benchmarks.run import Bench

    for test, profile, seed, rate, dt in todo:
        bench = Bench(bench_dir, timeout)   # re-read: another process may have measured meanwhile
        row = {"test": test, "profile": profile, "seed": seed, "rate_factor": rate, "dt_safety": dt}
        try:
            pack, rec = bench.measure_with_packing(job_spec(test, profile, seed, rate, dt))
        except Exception as err:  # noqa: BLE001 - one failed measurement is a line, not the end
            print(f"  {test} {profile} seed {seed} rate x{rate:g} dt {dt:g}: {err}", flush=True)
            continue
        row.update(run=rec["key"], packing=pack["key"] if pack else None)
        rows = [r for r in bench.data.get("accuracy_all", []) if _ident(r) != _ident(row)] + [row]
        bench.data["accuracy_all"] = rows
        bench.touched.add(("accuracy_all", None))
        bench.save()


# -- analysis ----------------------------------------------------------------------------------
def rows_of(data: dict, test: str) -> list[dict]:
    runs = data.get("runs", {})
    out = []
    for r in data.get("accuracy_all", []):
        if r["test"] != test:
            continue
        rec = runs.get(r["run"]) or {}
        macro = rec.get("macro") or {}
        out.append({**r, "status": rec.get("status"), "value": macro.get(VALUE[test]),
                    "cpu_s": rec.get("cpu_s"), "steps": rec.get("steps"), "n_disks": rec.get("n_disks"),
                    "E": macro.get("E"), "nu": macro.get("nu"), "overhead": rec.get("overhead")})
    return out


def pick(rows, profile, seed, rate, dt=DEFAULT_DT):
    for r in rows:
        if (r["profile"], r["seed"], r["rate_factor"], r["dt_safety"]) == (profile, seed, rate, dt) \
                and r["status"] == "ok" and r["value"]:
            return r
    return None


def reference(rows, profile) -> tuple[float | None, str]:
    """Seed 1 of the profile at rate -> 0 (from x1 and x1/2, linear in the rate), or what is there."""
    v1, vh, v2 = (pick(rows, profile, 1, f) for f in (1.0, 0.5, 2.0))
    if v1 and vh:
        return 2.0 * vh["value"] - v1["value"], "rate → 0 from ×1 and ×½"
    if v1 and v2:
        return 2.0 * v1["value"] - v2["value"], "rate → 0 from ×2 and ×1"
    return None, "none"


def table(data: dict) -> dict:
    """test -> rows with 'error' against their profile's reference (paper rows: the fast one)."""
    out = {}
    for test in TESTS:
        rows = rows_of(data, test)
        refs = {p: reference(rows, p) for p in ("smoke", "fast")}
        refs["paper"] = refs["fast"]
        for row in rows:
            ref = refs.get(row["profile"], (None, ""))[0]
            row["error"] = (row["value"] / ref - 1.0) if ref and row["value"] else None
        out[test] = {"rows": rows, "refs": refs}
    return out


def seed_scatter(rows, profile) -> tuple[float | None, float | None, int]:
    vals = [r["value"] for r in rows if r["profile"] == profile and r["rate_factor"] == 1.0
            and r["dt_safety"] == DEFAULT_DT and r["status"] == "ok" and r["value"]]
    if not vals:
        return None, None, 0
    return statistics.mean(vals), (statistics.stdev(vals) if len(vals) > 1 else None), len(vals)


def bias(t: dict, profile: str) -> float | None:
    """The default's (seed 1, rate x1, dt 0.7) quasi-static bias: value / rate -> 0 value - 1."""
    v1 = pick(t["rows"], profile, 1, 1.0)
    ref = t["refs"][profile][0]
    return v1["value"] / ref - 1.0 if v1 and ref else None


def cost_ratio(rows, profile, rate, dt=DEFAULT_DT) -> float | None:
    a, b = pick(rows, profile, 1, rate, dt), pick(rows, profile, 1, 1.0)
    return a["cpu_s"] / b["cpu_s"] if a and b and a["cpu_s"] and b["cpu_s"] else None


# -- report ------------------------------------------------------------------------------------
def markdown(data: dict) -> list[str]:
    tab = table(data)
    out = ["## 7. Accuracy vs time, all five tests (measured)", "",
           "Table 3's micro-parameters; shear at σn = 2 MPa, biaxial at σ3 = 2 MPa. Rate × = "
           "`numerics.rate_factor` (1 = 100 wave transits to the estimated peak, ½ = 200); dt safety = "
           "`numerics.dt_safety` (default 0.7). Error = value / reference − 1, the reference being the same "
           "profile's seed 1 extrapolated to rate → 0 from rate ×1 and ×½ (linear in the rate); paper rows "
           "are read against the fast reference. CPU s = the YADE process's user + system time "
           "(`benchmarks/accuracy.py`, one run at a time, niced). Figure: `docs/figures/accuracy_vs_time.png`. "
           "The paper profile is not in this matrix (phase P, not run here): one paper UCS cost 668 s CPU "
           "(section 5), 16× a fast one, so rate → 0 at each profile is the reference, and the paper-size "
           "effect stays section 5's UCS row (fast 36.97 → paper 34.98 MPa).", ""]
    out += ["| test | profile | seed | rate × | dt safety | status | value MPa | error | CPU s | steps | disks |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    order = {"smoke": 0, "fast": 1, "paper": 2}
    for test in TESTS:
        for r in sorted(tab[test]["rows"], key=lambda r: (order.get(r["profile"], 3), r["seed"],
                                                          -r["rate_factor"], r["dt_safety"])):
            out.append(f"| {test} | {r['profile']} | {r['seed']} | {r['rate_factor']:g} | {r['dt_safety']:g} | "
                       f"{r['status']} | {_mpa(r['value'])} | {_pct(r['error'])} | {_num(r['cpu_s'])} | "
                       f"{r['steps'] or 'n/a'} | {r['n_disks'] or 'n/a'} |")
    out += ["", "Per test: the reference (rate → 0), the **quasi-static bias of the default** (seed 1, rate ×1, "
            "dt 0.7 against rate → 0), what rate ×2 and dt safety 1.0 add to it and save in CPU, and the seed "
            "scatter (mean ± sample sd over seeds 1–3 at the default numerics, as % of the mean).", "",
            "| test | profile | reference MPa | bias of the default | rate ×2: error, CPU × | dt 1.0: error, CPU × | "
            "seeds: mean ± sd MPa (sd %) |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for test in TESTS:
        t = tab[test]
        for profile in ("smoke", "fast"):
            mean, sd, n = seed_scatter(t["rows"], profile)
            seeds = (f"{_mpa(mean)} ± {_mpa(sd)} ({100 * sd / mean:.1f}%, n = {n})" if mean and sd
                     else (f"{_mpa(mean)} (n = {n})" if mean else "n/a"))
            cells = []
            for rate, dt in ((2.0, DEFAULT_DT), (1.0, 1.0)):
                r = pick(t["rows"], profile, 1, rate, dt)
                cr = cost_ratio(t["rows"], profile, rate, dt)
                cells.append(f"{_pct(r['error'])}, {cr:.2f}" if r and r["error"] is not None and cr else "n/a")
            out.append(f"| {test} | {profile} | {_mpa(t['refs'][profile][0])} | {_pct(bias(t, profile))} | "
                       f"{cells[0]} | {cells[1]} | {seeds} |")
    return out + recommendations(tab)


# use -> (profile, rate factor, why): the settings compared in the recommendation table
USES = (("calibration loop (pipeline check)", "smoke", 1.0, "seconds per run"),
        ("calibration loop, table campaign", "fast", 1.0, "the default"),
        ("table campaign, rate ×2", "fast", 2.0, "plans A and B at fast"),
        ("final check", "fast", 0.5, "rate ×½"))


def recommendations(tab: dict) -> list[str]:
    """Per test and use: the setting's error against the fast rate -> 0 reference (seed 1), its seed
    scatter where measured, and its CPU cost."""
    out = ["", "Settings per use, against the **fast profile's rate → 0 value** (seed 1): error = the setting's "
           "seed-1 value / that reference − 1 (so smoke rows include the specimen-size effect), ± the seed sd "
           "of that profile at the default rate where 1–3 seeds were measured; CPU s of the seed-1 run.", "",
           "| test | use | setting | error vs fast rate → 0 | seed sd | CPU s |", "| --- | --- | --- | --- | --- | --- |"]
    for test in TESTS:
        t = tab[test]
        ref = t["refs"]["fast"][0]
        for use, profile, rate, why in USES:
            r = pick(t["rows"], profile, 1, rate)
            if not r or not ref:
                continue
            mean, sd, n = seed_scatter(t["rows"], profile)
            spread = f"±{100 * sd / mean:.1f}% (n = {n})" if sd else "n/a"
            out.append(f"| {test} | {use} | {profile}, rate ×{rate:g} ({why}) | {_pct(r['value'] / ref - 1)} | "
                       f"{spread} | {_num(r['cpu_s'])} |")
    return out + recommended(tab)


def _span(tab: dict, profile: str, rate: float, tests=TESTS) -> str:
    errs, cpus = [], []
    for test in tests:
        r, ref = pick(tab[test]["rows"], profile, 1, rate), tab[test]["refs"]["fast"][0]
        if r and ref:
            errs.append(r["value"] / ref - 1)
            cpus.append(r["cpu_s"] or 0.0)
    if not errs:
        return "not measured"
    if len(errs) == 1:
        return f"{_pct(errs[0])}, {cpus[0]:.0f} s CPU per run"
    return f"{_pct(min(errs))} to {_pct(max(errs))}, {min(cpus):.0f}–{max(cpus):.0f} s CPU per run"


def recommended(tab: dict) -> list[str]:
    """The recommended setting per use, with its measured error span (against fast rate -> 0) and cost."""
    rest = tuple(t for t in TESTS if t != "tension")
    return ["", "**Recommended settings** (errors against the fast profile's rate → 0 value, seed 1, all five tests):",
            f"- calibration loop: **fast, rate ×1** (the default: {_span(tab, 'fast', 1.0)}); smoke "
            f"({_span(tab, 'smoke', 1.0)}) checks the input and the pipeline only: its small specimens add a size "
            "effect and a seed scatter larger than any numerics.",
            f"- table campaign (plans A..I, BR at fast): **rate ×1**, except direct tension (plans A, B) at **rate ×2** "
            f"(tension {_span(tab, 'fast', 2.0, ('tension',))}; the other tests at ×2: {_span(tab, 'fast', 2.0, rest)}, "
            "so they keep ×1).",
            f"- final check of a calibrated set: **fast at rate ×½** ({_span(tab, 'fast', 0.5)}), or the paper profile "
            "for the specimen-size effect (section 5: UCS fast → paper −5.4%, at 16× the CPU of a fast run)."]


def _mpa(v) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v / 1e6:.2f}"


def _pct(v) -> str:
    return "n/a" if v is None else f"{100 * v:+.1f}%"


def _num(v) -> str:
    return "n/a" if v is None else f"{v:.1f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", type=Path, default=ROOT / "slt-out" / "bench")
    ap.add_argument("--phases", default="A,B,D,C,E,F", help="in this order (the cheap and most telling first)")
    ap.add_argument("--tests", default=",".join(TESTS))
    ap.add_argument("--timeout", type=float, default=7200.0)
    ap.add_argument("--report-only", action="store_true", help="only the figure and the section")
    ap.add_argument("--figure", type=Path, default=ROOT / "docs" / "figures" / "accuracy_vs_time.png")
    ap.add_argument("--markdown", type=Path, default=None, help="put the section into this file")
    args = ap.parse_args(argv)
    if not args.report_only:
        measure(args.dir, args.phases, args.timeout, [t for t in args.tests.split(",") if t])
    data = json.loads((args.dir / "measurements.json").read_text())
    from benchmarks import accuracy_figure

    print(accuracy_figure.figure(table(data), args.figure, LABEL, DEFAULT_DT))
    lines = markdown(data)
    from benchmarks.sections import publish
    return publish(lines, args.markdown, "accuracy")


if __name__ == "__main__":
    sys.exit(main())
