"""`make bench`: what slt's runs cost in time and what accuracy costs, written to docs/benchmarks.md.

    .venv/bin/python benchmarks/run.py --out docs/benchmarks.md [--dir slt-out/bench] [--fresh]
        [--profiles smoke,fast] [--paper] [--run-plans C] [--workers 2] [--rates 0.5,2]
        [--smoke-seeds 3] [--timeout 3600] [--nice 0] [--report-only]

Measured (with the real runner, `slt_cli.engine.runner.run_one`, one run at a time, each in a process
of its own so that its CPU time and peak RSS are its own): one run of each test kind and its packing per
profile; UCS at several profiles, seeds and loading rates (accuracy vs time); with --run-plans, whole
plans on --workers workers.  Extrapolated (benchmarks/extrapolation.py, with slt_cli/engine/costs.py):
every plan A–I and BR at the fast profile from those runs.  Raw numbers go to DIR/measurements.json;
a rerun reuses every finished run and its recorded measurement (runs found finished without one are
shown as cached, not timed).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks import report, sections  # noqa: E402
from benchmarks.extrapolation import KINDS, extrapolate_plans, kind_spec, model_check  # noqa: E402
from benchmarks.machine import current_template_hashes, machine_info  # noqa: E402
from slt_cli.files import write_atomic  # noqa: E402
from slt_cli.units import fmt_duration  # noqa: E402

MEASURE = Path(__file__).with_name("measure_one.py")


# -- measuring ---------------------------------------------------------------------------------
class Bench:
    def __init__(self, bench_dir: Path, timeout: float | None, log=print):
        self.dir = bench_dir
        self.dir.mkdir(parents=True, exist_ok=True)
        self.timeout = timeout
        self.log = log
        self.path = self.dir / "measurements.json"
        self.data = json.loads(self.path.read_text()) if self.path.exists() else {"runs": {}, "plans": {}}
        self.data.setdefault("runs", {})
        self.data.setdefault("plans", {})
        self.touched: set = set()   # (section, key) this process measured or set

    def set_kind(self, profile: str, label: str, keys: dict) -> None:
        self.data.setdefault("kinds", {}).setdefault(profile, {})[label] = keys
        self.touched.add(("kinds", (profile, label)))

    def set_accuracy(self, rows: list[dict]) -> None:
        self.data["accuracy"] = merge_rows(self.data.get("accuracy", []), rows)
        self.touched.update(("accuracy", _ident(r)) for r in rows)

    def save(self) -> None:
        """Merge into what is on disk (another run.py, e.g. a --run-plans one, may share the folder)."""
        try:
            disk = json.loads(self.path.read_text()) if self.path.exists() else {}
        except ValueError:
            disk = {}
        # what this process set wins; everything else is taken from the disk (it may be newer)
        merged = {**disk, **self.data}
        for k in ("runs", "plans"):
            mine = {key: v for key, v in self.data.get(k, {}).items() if (k, key) in self.touched}
            merged[k] = {**self.data.get(k, {}), **disk.get(k, {}), **mine}
        kinds = {p: dict(v) for p, v in self.data.get("kinds", {}).items()}
        for prof, v in disk.get("kinds", {}).items():
            kinds.setdefault(prof, {}).update(v)
        for prof, v in self.data.get("kinds", {}).items():
            for label, keys in v.items():
                if ("kinds", (prof, label)) in self.touched:
                    kinds[prof][label] = keys
        merged["kinds"] = kinds
        mine = [r for r in self.data.get("accuracy", []) if ("accuracy", _ident(r)) in self.touched]
        merged["accuracy"] = merge_rows(disk.get("accuracy", self.data.get("accuracy", [])), mine)
        self.data = merged
        write_atomic(self.path, json.dumps(self.data, indent=1, sort_keys=True, default=str))

    def measure(self, spec: dict) -> dict:
        """One run (test or packing): the recorded measurement if it finished before, else run it now."""
        from slt_cli.engine import runner

        planned = runner.plan_run(spec)
        key = planned.key
        rec = self.data["runs"].get(key)
        old = self.data["runs"].get(planned.legacy_key)
        if rec is None and old and runner.is_done(planned, self.dir, adopt=True):
            # measured under its key before template hashes left comments out: the same run, adopted
            rec = dict(old, key=key, path=str(planned.result_path(self.dir)))
            self.data["runs"][key] = rec
            self.touched.add(("runs", key))
        if rec and rec.get("status") in runner.FINAL and planned.result_path(self.dir).exists():
            return rec
        t0 = time.strftime("%H:%M:%S")
        cmd = [sys.executable, str(MEASURE), json.dumps(spec), str(self.dir),
               "" if self.timeout is None else str(self.timeout)]
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT,
                              timeout=None if self.timeout is None else self.timeout * 2 + 60)
        line = next((ln for ln in proc.stdout.splitlines() if ln.startswith("SLT-BENCH ")), None)
        if line is None:
            tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"measuring {spec.get('kind')} failed: {tail}")
        rec = json.loads(line[len("SLT-BENCH "):])
        rec.update(_file_facts(Path(rec["path"]), planned.kind))
        rec["label_spec"] = _describe(spec)
        rec["measured_at"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        rec["niceness"] = os.nice(0)
        if rec["cached"]:
            rec["cpu_s"] = rec["max_rss_mb"] = None  # not run by us: no timing of our own
        self.data["runs"][rec["key"]] = rec
        self.touched.add(("runs", rec["key"]))
        self.save()
        self.log(f"  {t0} {planned.kind:10s} {rec['label_spec']:38s} {rec['status']:7s} "
                 f"wall {rec['wall_script_s']:7.1f} s  cpu {_num(rec['cpu_s'])} s  "
                 f"disks {rec.get('n_disks')}  steps {rec.get('steps')}"
                 + ("  (cached)" if rec["cached"] else ""))
        return rec

    def measure_with_packing(self, spec: dict) -> tuple[dict | None, dict]:
        from slt_cli.engine import runner

        planned = runner.plan_run(spec)
        pack = self.measure(planned.packing.spec) if planned.packing is not None else None
        return pack, self.measure(spec)


def _num(v) -> str:
    return "   n/a" if v is None else f"{v:6.1f}"


def _describe(spec: dict) -> str:
    if spec.get("kind") == "packing":
        return f"{spec['width'] * 1e3:g}x{spec['height'] * 1e3:g} mm rmin {spec['rmin'] * 1e3:g} mm"
    parts = [spec["profile"], f"seed {spec['seed']}"]
    ld, nm = spec["loading"], spec["numerics"]
    if ld.get("elastic_only"):
        parts.append("elastic only")
    if nm.get("rate_factor", 1.0) != 1.0:
        parts.append(f"rate x{nm['rate_factor']:g}")
    return ", ".join(parts)


def _file_facts(path: Path, kind: str) -> dict:
    """steps, disks, template hash (and macro properties of a test) from the finished file."""
    out: dict = {}
    if not path.exists():
        return out
    try:
        import h5py

        with h5py.File(path, "r") as f:
            a = f.attrs
            out["steps"] = int(a.get("steps", 0))
            out["dt"] = float(a.get("dt", 0.0)) if "dt" in a else None
            th = a.get("template_hash", "")
            out["template_hash"] = th.decode() if isinstance(th, bytes) else str(th)
            src = f["specimen"].attrs if "specimen" in f else a
            out["n_disks"] = int(src.get("n_disks", 0))
            if "n_bonds" in src:
                out["n_bonds"] = int(src["n_bonds"])
    except OSError as err:
        out["file_error"] = str(err)
        return out
    if kind != "packing":
        try:
            from slt_cli.engine import parse

            macro = parse.macro_properties(path)
            out["macro"] = {k: macro[k] for k in ("sigma_t", "fc", "E", "nu", "tau_peak",
                                                  "peak_deviator", "stop_reason") if k in macro}
        except Exception as err:  # noqa: BLE001 - a parse problem is a benchmark note, not a crash
            out["macro_error"] = f"{type(err).__name__}: {err}"
    return out


# -- what to measure ---------------------------------------------------------------------------
def measure_kinds(bench: Bench, profiles, kinds) -> None:
    for profile in profiles:
        bench.log(f"per-kind costs at the {profile} profile")
        for label in kinds:
            pack, rec = bench.measure_with_packing(kind_spec(label, profile))
            bench.set_kind(profile, label, {"run": rec["key"], "packing": pack["key"] if pack else None})
            bench.save()


def measure_accuracy(bench: Bench, profiles, smoke_seeds: int, rates) -> None:
    bench.log("accuracy vs time (UCS, table 3)")
    rows = []
    for profile in profiles:
        seeds = range(1, smoke_seeds + 1) if profile == "smoke" else (1,)
        for seed in seeds:
            pack, rec = bench.measure_with_packing(kind_spec("ucs", profile, seed))
            rows.append({"profile": profile, "seed": seed, "rate_factor": 1.0, "run": rec["key"],
                         "packing": pack["key"] if pack else None})
    if "fast" in profiles:
        # elastic-only: E and nu without the failure (fc is then only the largest stress reached)
        pack, rec = bench.measure_with_packing(kind_spec("ucs-elastic", "fast"))
        rows.append({"profile": "fast", "seed": 1, "rate_factor": 1.0, "run": rec["key"],
                     "packing": pack["key"] if pack else None, "test": "ucs-elastic"})
        for rf in rates:
            pack, rec = bench.measure_with_packing(kind_spec("ucs", "fast", 1, rf))
            rows.append({"profile": "fast", "seed": 1, "rate_factor": rf, "run": rec["key"],
                         "packing": pack["key"] if pack else None})
    if rows:
        bench.set_accuracy(rows)
        bench.save()


def _ident(r: dict) -> tuple:
    return (r["profile"], r["seed"], r["rate_factor"], r.get("test", "ucs"))


def merge_rows(old: list[dict], new: list[dict]) -> list[dict]:
    """Accuracy rows of this call replace those of the same (profile, seed, rate, test); others stay."""
    fresh = {_ident(r) for r in new}
    return [r for r in old if _ident(r) not in fresh] + new


def run_plans(bench: Bench, names, workers: int) -> None:
    from slt_cli.engine import executor
    from slt_cli.plans import definitions

    for name in names:
        items = definitions.expand(name, profile="fast")
        out = bench.dir / "plans"
        bench.log(f"plan {name} at the fast profile: {len(items)} runs on {workers} workers into {out}")
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.monotonic()
        with executor.LocalExecutor(workers) as ex:
            outcomes = executor.execute(items, out, ex, timeout=bench.timeout)
        wall = time.monotonic() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        statuses: dict[str, int] = {}
        for o in outcomes:
            statuses[o.result.status] = statuses.get(o.result.status, 0) + 1
        fresh = sum(1 for o in outcomes if not o.result.cached)
        rec = {"runs": len(items), "fresh": fresh, "cached": len(outcomes) - fresh, "statuses": statuses,
               "wall_s": wall, "cpu_s": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
               "run_wall_sum_s": sum(o.result.wall_time for o in outcomes if not o.result.cached),
               "workers": workers, "measured_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
               "load_after": os.getloadavg()[0]}
        prev = bench.data["plans"].get(name)
        if fresh == 0 and prev:
            bench.log(f"  plan {name}: all {len(items)} runs were finished already; keeping the earlier timing")
        else:
            bench.data["plans"][name] = rec
            bench.touched.add(("plans", name))
        bench.save()
        bench.log(f"  plan {name}: {statuses} in {wall:.0f} s wall, {rec['cpu_s']:.0f} s CPU ({fresh} fresh)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/benchmarks.md", help="markdown file to write")
    ap.add_argument("--dir", default="slt-out/bench", help="benchmark run folder (reused: reruns are cheap)")
    ap.add_argument("--fresh", action="store_true", help="measure everything again in a new temporary folder")
    ap.add_argument("--profiles", default="smoke,fast", help="profiles of the per-kind costs")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--paper", action="store_true", help="also a paper-profile packing and UCS (slow)")
    ap.add_argument("--run-plans", default="", help="plans to run fully at the fast profile, e.g. C")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rates", default="0.5,2", help="rate_factor values of the fast UCS (accuracy vs time)")
    ap.add_argument("--smoke-seeds", type=int, default=3, help="seeds of the smoke UCS (scatter)")
    ap.add_argument("--timeout", type=float, default=3600.0, help="per-run timeout, s")
    ap.add_argument("--nice", type=int, default=0, help="raise this process's niceness first")
    ap.add_argument("--report-only", action="store_true", help="rewrite the markdown from measurements.json")
    ap.add_argument("--note", action="append", default=[], help="a line for the doc's conditions section")
    args = ap.parse_args(argv)

    if args.nice:
        os.nice(args.nice)
    bench_dir = Path(tempfile.mkdtemp(prefix="slt-bench-")) if args.fresh else Path(args.dir)
    bench = Bench(bench_dir.resolve(), args.timeout)
    print(f"benchmark folder {bench.dir}")
    profiles = [p for p in args.profiles.split(",") if p]
    kinds = [k for k in args.kinds.split(",") if k]
    rates = [float(r) for r in args.rates.split(",") if r]
    measuring = bool(profiles and kinds)
    if not args.report_only:
        if measuring:  # a plans-only call leaves the per-kind conditions as they were
            bench.data.setdefault("conditions", {})["start"] = machine_info()
            bench.data["conditions"]["notes"] = args.note
            bench.data["conditions"]["niceness"] = os.nice(0)
            bench.save()
        measure_kinds(bench, profiles, kinds)
        measure_accuracy(bench, profiles, args.smoke_seeds, rates)
        if args.paper:
            bench.log("paper profile: genesis and one UCS")
            pack, rec = bench.measure_with_packing(kind_spec("ucs", "paper"))
            bench.set_accuracy([{"profile": "paper", "seed": 1, "rate_factor": 1.0, "run": rec["key"],
                                 "packing": pack["key"] if pack else None}])
            bench.set_kind("paper", "ucs", {"run": rec["key"], "packing": pack["key"] if pack else None})
            bench.save()
        if args.run_plans:
            run_plans(bench, [p for p in args.run_plans.split(",") if p], args.workers)
        if measuring:
            bench.data["conditions"]["end_loadavg"] = os.getloadavg()
            bench.save()
    data = bench.data
    data["extrapolation"] = extrapolate_plans(data, args.workers)
    data["model_check"] = model_check(data)
    data["current_templates"] = current_template_hashes()
    data["current_templates_raw"] = current_template_hashes(raw=True)
    data["machine"] = data.get("conditions", {}).get("start") or machine_info()
    data["bench_dir"] = str(bench.dir)
    bench.save()
    text = report.markdown(data)
    out = Path(args.out)
    if not out.is_absolute():
        out = ROOT / out
    out.write_text(sections.kept_sections(out, text))  # the sections of executors, overhead, accuracy stay
    print(f"wrote {out}")
    for p in data["extrapolation"]["plans"]:
        print(f"  plan {p['plan']:2s} {p['runs']:4d} runs {p['packings']:3d} packings: "
              f"estimate {fmt_duration(p['estimate_s'])} on {args.workers} workers (extrapolated)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
