"""Accuracy against time across profiles: each of the five tests at smoke and fast (seeds 1-3) read against
the paper profile (the mean of seeds 1-2), with the CPU seconds of each run.

    .venv/bin/python benchmarks/accuracy_profiles.py --dir slt-out/bench --csv docs/data/accuracy-profiles.csv \\
        --figure docs/figures/accuracy_vs_profile.png --markdown docs/benchmarks.md
    .venv/bin/python benchmarks/accuracy_profiles.py --report-only ...   # figure and section from the CSV

Table 3's micro-parameters at the default numerics (rate x1, dt safety 0.7), shear at 2 MPa normal stress,
biaxial at 2 MPa confinement: benchmarks/accuracy.py's runs, measured one at a time through its Bench (each
finished run is recorded in DIR/measurements.json and never run again, so a stopped campaign resumes).
The jobs run cheapest first (smoke, fast, then paper seed 1 of every test, then seed 2), so a partial
campaign is read as far as it got (rerun it: measurements.json keeps every finished run); the section says
which paper seeds a test has.
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.accuracy import DEFAULT_DT, LABEL, TESTS, VALUE, job_spec  # noqa: E402

SEEDS = {"smoke": (1, 2, 3), "fast": (1, 2, 3), "paper": (1, 2)}
PROFILES = tuple(SEEDS)
COLUMNS = ["test", "profile", "seed", "status", "value_MPa", "cpu_s", "n_disks"]
MARKS = {"smoke": "o", "fast": "s", "paper": "^"}
COLOURS = {"smoke": "C1", "fast": "C0", "paper": "k"}


def jobs(tests=TESTS, profiles=PROFILES) -> list[tuple[str, str, int]]:
    """(test, profile, seed), cheapest first: a stopped campaign has the most complete comparison."""
    first = [(t, p, s) for p in ("smoke", "fast") if p in profiles for s in SEEDS[p] for t in tests]
    return first + [(t, "paper", s) for s in SEEDS["paper"] if "paper" in profiles for t in tests]


def measure(bench_dir: Path, timeout: float | None, out: Path, tests=TESTS, profiles=PROFILES) -> list[dict]:
    """Run what is missing (accuracy.py's runs, one home for them); the rows of every job measured so far,
    written to the CSV ``out`` (its rows for profiles not asked for are kept)."""
    import json

    from benchmarks.accuracy import measure_jobs, rows_of
    todo = jobs(tests, profiles)
    measure_jobs(bench_dir, [(t, p, s, 1.0, DEFAULT_DT) for t, p, s in todo], timeout)
    data = json.loads((bench_dir / "measurements.json").read_text())
    got = {(r["test"], r["profile"], r["seed"]): r for t in tests for r in rows_of(data, t)
           if r["rate_factor"] == 1.0 and r["dt_safety"] == DEFAULT_DT}
    rows = [r for r in read_csv(out) if r["profile"] not in profiles] if out.exists() else []
    for job in todo:
        r = got.get(job)
        if r is not None:
            rows.append({"test": job[0], "profile": job[1], "seed": job[2], "status": r["status"],
                         "value_MPa": round(r["value"] / 1e6, 4) if r["value"] else "", "cpu_s": r["cpu_s"] or "",
                         "n_disks": r["n_disks"] or ""})
    write_csv(rows, out)
    return rows


def write_csv(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        w.writerows(rows)


def read_csv(path: Path) -> list[dict]:
    with open(path) as f:
        return [{**r, "seed": int(r["seed"]), "value_MPa": float(r["value_MPa"]) if r["value_MPa"] else None,
                 "cpu_s": float(r["cpu_s"]) if r["cpu_s"] else None} for r in csv.DictReader(f)]


def summary(rows: list[dict]) -> dict:
    """test -> profile -> {values, cpu, mean, sd, error (of the mean against the paper mean), errors}."""
    out = {}
    for test in TESTS:
        per = {}
        for p in PROFILES:
            ok = [r for r in rows if r["test"] == test and r["profile"] == p and r["status"] == "ok"
                  and r["value_MPa"]]
            vals = [r["value_MPa"] for r in ok]
            per[p] = {"values": vals, "cpu": [r["cpu_s"] for r in ok if r["cpu_s"]],
                      "mean": statistics.mean(vals) if vals else None,
                      "sd": statistics.stdev(vals) if len(vals) > 1 else None}
        ref = per["paper"]["mean"]
        for p in PROFILES:
            d = per[p]
            d["error"] = d["mean"] / ref - 1.0 if ref and d["mean"] else None
            d["errors"] = [v / ref - 1.0 for v in d["values"]] if ref else []
        out[test] = per
    return out


def markdown(tab: dict) -> list[str]:
    out = ["## 10. Accuracy against time across profiles (measured)", "",
           "Each test of table 3's model at the default numerics, read against the **paper profile** (the mean "
           "of its seeds; the size a result would be quoted at). Error = the profile's seed mean / the paper "
           "mean − 1, ± the seed sd as % of the paper mean; CPU s = the median over the profile's runs "
           "(one run at a time, `benchmarks/accuracy_profiles.py`, raw rows in docs/data/accuracy-profiles.csv). "
           "Figure: `docs/figures/accuracy_vs_profile.png`.", "",
           "| test | paper MPa (seeds) | paper CPU s | fast: error vs paper (seeds) | fast CPU s | "
           "smoke: error vs paper (seeds) | smoke CPU s |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for test in TESTS:
        t = tab[test]
        pp = t["paper"]
        paper = (f"{pp['mean']:.2f}" + (f" ± {pp['sd']:.2f}" if pp["sd"] else "") + f" ({len(pp['values'])})"
                 if pp["mean"] else "not measured")
        cells = []
        for p in ("fast", "smoke"):
            d = t[p]
            if d["error"] is None:
                cells.append(f"n/a ({len(d['values'])})" if d["values"] else "not measured")
            else:
                sd = f" ± {100 * d['sd'] / pp['mean']:.1f}%" if d["sd"] else ""
                cells.append(f"{100 * d['error']:+.1f}%{sd} ({len(d['values'])})")
            cells.append(_med(d["cpu"]))
        out.append(f"| {LABEL[test]} | {paper} | {_med(pp['cpu'])} | " + " | ".join(cells) + " |")
    return out


def _med(v) -> str:
    return f"{statistics.median(v):.1f}" if v else "n/a"


def figure(tab: dict, path: Path) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(TESTS), figsize=(3.2 * len(TESTS), 3.6), sharey=True)
    for ax, test in zip(axes, TESTS):
        t = tab[test]
        ref = t["paper"]["mean"]
        if not ref:
            ax.text(0.5, 0.5, "paper profile\nnot measured", ha="center", va="center", transform=ax.transAxes)
        for p in PROFILES:
            d = t[p]
            if not ref or not d["values"]:
                continue
            cpu = statistics.median(d["cpu"]) if d["cpu"] else math.nan
            ax.scatter([cpu] * len(d["errors"]), [100 * e for e in d["errors"]], marker=MARKS[p], s=30,
                       facecolors="none", edgecolors=COLOURS[p], zorder=3)
            ax.errorbar(cpu * 1.25, 100 * d["error"], yerr=100 * (d["sd"] or 0.0) / ref, fmt=MARKS[p],
                        color=COLOURS[p], capsize=4, ms=7, zorder=4, label=f"{p} ({len(d['values'])} seeds)")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xscale("log")
        ax.set_title(f"{LABEL[test]}" + (f"\npaper {ref:.2f} MPa" if ref else ""), fontsize=9)
        ax.set_xlabel("CPU s per run")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("error vs paper profile, %")
    handles, labels = next(((h, lab) for h, lab in (a.get_legend_handles_labels() for a in axes) if h), ([], []))
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=3, frameon=False, fontsize=9)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return f"wrote {path}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dir", type=Path, default=ROOT / "slt-out" / "bench")
    ap.add_argument("--tests", default=",".join(TESTS))
    ap.add_argument("--profiles", default=",".join(PROFILES), help="measure these (the CSV keeps the others)")
    ap.add_argument("--timeout", type=float, default=7200.0)
    ap.add_argument("--csv", type=Path, default=ROOT / "docs" / "data" / "accuracy-profiles.csv")
    ap.add_argument("--report-only", action="store_true", help="the figure and the section from --csv")
    ap.add_argument("--figure", type=Path, default=ROOT / "docs" / "figures" / "accuracy_vs_profile.png")
    ap.add_argument("--markdown", type=Path, default=None, help="put the section into this file")
    a = ap.parse_args(argv)
    if not a.report_only:
        measure(a.dir, a.timeout, a.csv, [t for t in a.tests.split(",") if t],
                [p for p in a.profiles.split(",") if p])
    tab = summary(read_csv(a.csv))
    print(figure(tab, a.figure))
    lines = markdown(tab)
    from benchmarks.sections import publish
    return publish(lines, a.markdown, "accuracy_profiles")


if __name__ == "__main__":
    sys.exit(main())
