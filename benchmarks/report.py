"""docs/benchmarks.md from the benchmark data (a pure function of the dict run.py assembles)."""

from __future__ import annotations

import math

from slt_cli.engine.scenes import TRANSITS_TO_PEAK

from slt_cli.units import fmt_duration

M, X = "measured", "extrapolated"


def _f(v, digits=1, scale=1.0) -> str:
    if v is None or (isinstance(v, float) and (math.isnan(v) or math.isinf(v))):
        return "n/a"
    return f"{v * scale:.{digits}f}"


def _table(header: list[str], rows: list[list]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out


def _timed(rec: dict | None) -> bool:
    return bool(rec) and not rec.get("cached") and rec.get("cpu_s") is not None


def _template_of(rec: dict) -> str:
    return "packing.py.j2" if rec.get("kind") == "packing" else f"{rec.get('kind')}.py.j2"


def machine_lines(data: dict) -> list[str]:
    m = data.get("machine", {})
    v = m.get("versions", {}) or {}
    cond = data.get("conditions", {})
    lines = [
        f"- Date: {m.get('date', 'n/a')}; git commit: {m.get('commit', 'n/a')}"
        + (f" ({m['dirty_files']} files uncommitted)" if m.get("dirty_files") else ""),
        f"- Machine: {m.get('nproc', '?')} CPUs ({m.get('cpu', 'unknown CPU')}), "
        f"{_f(m.get('memory_gb'))} GB memory",
        "- YADE " + str(v.get("yade", v.get("error", "n/a"))) + f", h5py {v.get('h5py', 'n/a')}, "
        f"numpy {v.get('numpy', 'n/a')}, python {v.get('python', 'n/a')} (the runner's profile `versions()`)",
        f"- Benchmark folder: `{data.get('bench_dir', 'n/a')}` (raw numbers: `measurements.json` there)",
    ]
    la = m.get("loadavg")
    end = cond.get("end_loadavg")
    if la:
        lines.append(f"- Load average at the start {la[0]:.1f}" + (f", at the end {end[0]:.1f}" if end else "")
                     + f" on {m.get('nproc', '?')} CPUs; benchmark niceness {cond.get('niceness', 0)}")
    for note in cond.get("notes", []) or []:
        lines.append(f"- {note}")
    return lines


def kinds_section(data: dict) -> list[str]:
    runs = data.get("runs", {})
    rows = []
    order = {"smoke": 0, "fast": 1, "paper": 2}
    kind_order = ("tension", "brazilian", "ucs", "ucs-elastic", "shear", "biaxial")
    for profile, kinds in sorted(data.get("kinds", {}).items(), key=lambda kv: order.get(kv[0], 9)):
        for label, keys in sorted(kinds.items(), key=lambda kv: (kind_order.index(kv[0])
                                                                  if kv[0] in kind_order else 99)):
            r = runs.get(keys["run"]) or {}
            p = runs.get(keys.get("packing")) if keys.get("packing") else None
            timed = _timed(r)
            cpu, wall = r.get("cpu_s"), r.get("wall_script_s")
            rows.append([
                profile, label, r.get("status", "n/a"), r.get("n_disks", "n/a"), r.get("steps", "n/a"),
                _f(wall), _f(r.get("wall_process_s")) if timed else "cached",
                _f(cpu) if timed else "not timed",
                _f(cpu / r["wall_process_s"], 2) if timed and r.get("wall_process_s") else "n/a",
                _f(r.get("max_rss_mb"), 0) if timed else "n/a",
                (f"{p.get('n_disks', '?')} disks, {_f(p.get('cpu_s'))} s CPU / {_f(p.get('wall_script_s'))} s"
                 if p and _timed(p) else (f"{p.get('n_disks', '?')} disks, cached" if p else "none")),
            ])
    out = ["## 1. Cost of one run per test kind (" + M + ")", "",
           "One run at a time through `slt_cli.engine.runner.run_one`, each in a process of its own "
           "(`benchmarks/measure_one.py`), table 3's micro-parameters, seed 1; shear at 2 MPa normal stress, "
           "biaxial at 2 MPa confinement; `ucs-elastic` stops once E and ν are measured. Wall (script) is the "
           "script's own clock (`wall_time` attribute), wall (process) includes starting Python and importing "
           "YADE; CPU is user + system time of the YADE child (`getrusage(RUSAGE_CHILDREN)`, so it includes "
           "the ~1 s of starting Python and importing YADE), which a shared CPU does not inflate the way it "
           "inflates wall time; CPU/wall is CPU over wall (process), below 1 when the CPU was shared. Peak RSS is the child's `ru_maxrss`. "
           "The packing column is the genesis of that run's specimen (its own run, shared by every test of "
           "the same geometry and seed).", ""]
    out += _table(["profile", "test", "status", "disks", "steps", "wall (script) s", "wall (process) s",
                   "CPU s", "CPU/wall", "peak RSS MB", "packing"], rows)
    notes = []
    for profile, kinds in data.get("kinds", {}).items():
        for label, keys in kinds.items():
            r = runs.get(keys["run"]) or {}
            if r.get("status") not in (None, "ok"):
                reason = r.get("reason", "")
                if not reason.startswith(str(r.get("status"))):
                    reason = f"{r.get('status')}: {reason}"
                notes.append(f"- {profile} {label}: {reason} (a failed run's "
                             "time is what it cost to fail, not the cost of the test)")
            if r.get("packing_made_inline"):
                notes.append(f"- {profile} {label}: its packing was made in the same process (the templates "
                             "changed between the two calls), so its peak RSS is the larger of the two")
    if notes:
        out += [""] + notes
    return out


def _stats(values):
    vals = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    if not vals:
        return None, None
    mean = sum(vals) / len(vals)
    sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (len(vals) - 1)) if len(vals) > 1 else None
    return mean, sd


def accuracy_summary(data: dict) -> list[str]:
    """smoke seeds' mean and scatter against the fast (and paper) run, and what each costs."""
    runs = data.get("runs", {})
    by = {}
    for a in data.get("accuracy", []):
        r = runs.get(a["run"]) or {}
        if a.get("test") == "ucs-elastic" or a["rate_factor"] != 1.0 or r.get("status") != "ok":
            continue
        by.setdefault(a["profile"], []).append(r)
    if "smoke" not in by or len(by) < 2:
        return []
    out = []
    smoke = by["smoke"]
    for prof in ("fast", "paper"):
        if prof not in by:
            continue
        ref = by[prof][0]
        parts = []
        for name, scale, unit in (("fc", 1e-6, "MPa"), ("E", 1e-9, "GPa"), ("nu", 1.0, "")):
            mean, sd = _stats([(r.get("macro") or {}).get(name) for r in smoke])
            val = (ref.get("macro") or {}).get(name)
            if mean is None or val is None:
                continue
            sd_txt = f" ± {sd * scale:.2f}" if sd is not None else ""
            u = f" {unit}" if unit else ""
            parts.append(f"{name} {mean * scale:.2f}{sd_txt}{u} vs {val * scale:.2f}{u} "
                         f"({(mean - val) / val * 100:+.0f} %)")
        c_s, _ = _stats([r.get("cpu_s") for r in smoke])
        cost = (f"; a {prof} run costs {ref['cpu_s'] / c_s:.0f}× a smoke run in CPU time"
                if c_s and ref.get("cpu_s") else "")
        out.append(f"- smoke ({len(smoke)} seeds, mean ± sd) against {prof} (seed 1): " + "; ".join(parts) + cost
                   + " (computed from the rows above).")
    return out


def model_section(data: dict) -> list[str]:
    rows = [[c["kind"], _f(c["smoke_s"]), _f(c["predicted_fast_s"]), _f(c["measured_fast_s"]),
             _f(c["ratio"], 2), c["basis"]] for c in data.get("model_check", [])]
    out = ["## 2. The scaling law used for extrapolation, checked", "",
           "A test run's cost is taken as proportional to N·L/Rmin (disks × loaded length / smallest "
           "radius: the loading lasts a fixed number of wave transits of the specimen and the time step "
           "goes with Rmin), scaled from the measured fast run of the same kind "
           "(`slt_cli/engine/costs.py`). Check: the fast runs predicted from the smoke runs "
           "(a factor of ~4–6 in disks).", ""]
    if rows:
        out += _table(["test", "smoke (" + M + ") s", "fast predicted (" + X + ") s",
                       "fast (" + M + ") s", "measured / predicted", "basis"], rows)
    else:
        out.append("(no smoke and fast pair measured yet)")
    law = data.get("extrapolation", {}).get("packing_law")
    pts = data.get("extrapolation", {}).get("packing_points", [])
    if law:
        out += ["", f"Packings: cost = {law[0]:.3g} s · N^{law[1]:.2f}, least squares in log-log through "
                f"{len(pts)} measured packing(s) (N, CPU s): "
                + ", ".join(f"({int(n)}, {c:.1f})" for n, c in sorted(pts)) + "."]
    return out


def plans_section(data: dict) -> list[str]:
    ex = data.get("extrapolation", {})
    w = ex.get("workers", 2)
    refs = ex.get("refs", {})
    rows = []
    for p in ex.get("plans", []):
        kinds = ", ".join(f"{n} {k}" for k, n in p["kinds"].items())
        partial = "" if p["complete"] else " (partial)"
        rows.append([p["plan"], kinds, p["runs"], p["packings"],
                     fmt_duration(p["tests_s"]) + (partial if p["tests_s"] is not None else ""),
                     fmt_duration(p["packings_s"]) + (partial if p["packings_s"] is not None else ""), fmt_duration(p["naive_s"]),
                     fmt_duration(p["estimate_s"]) if p["complete"] else "n/a (a kind not measured)",
                     _f(p.get("max_units_ratio"), 0)])
    out = [f"## 3. Time per plan at the fast profile on {w} workers ({X})", "",
           "Counts come from `slt_cli.plans.definitions.expand(plan, profile='fast')` (distinct run keys "
           "and packing keys; a plan alone, not sharing runs with another). Σ tests scales each run from "
           "the measured fast run of its kind by N·L/Rmin (section 2); Σ packings uses the packing power "
           "law; estimate = (Σ tests + Σ packings) / workers (perfect sharing; never below the longest run). "
           "\"Same cost\" charges every run the reference run's cost (no scaling), to show how much the "
           "geometry matters. \"Max scale\" is the costliest run's N·L/Rmin over that of the kind's table-3 run at this profile. "
           "Reference costs: " + (", ".join(f"{k} {v.get('profile_cost', v['cost']):.1f} s ({v['basis']})" for k, v in refs.items())
                                  or "none measured") + ".", ""]
    out += _table(["plan", "runs per kind", "runs", "packings", "Σ tests (1 worker)", "Σ packings",
                   f"same cost, /{w}", f"estimate on {w} workers", "max scale"], rows)
    if ex.get("total_s") is not None:
        out += ["", f"All plans A–I and BR together ({ex['total_runs']} distinct runs, {ex['total_packings']} "
                f"packings): {fmt_duration(ex['total_s'])} on {w} workers ({X})."]
    return out


def measured_plans_section(data: dict) -> list[str]:
    plans = data.get("plans", {})
    est = {p["plan"]: p for p in data.get("extrapolation", {}).get("plans", [])}
    out = ["## 4. Plans run in full (" + M + ")", ""]
    if not plans:
        return out + ["None run yet: `benchmarks/run.py --run-plans C` runs plan C at the fast profile "
                      "(section 3 gives its expected time)."]
    rows = []
    for name, r in plans.items():
        e = est.get(name, {})
        rows.append([name, r["runs"], r["fresh"], ", ".join(f"{k} {v}" for k, v in r["statuses"].items()),
                     r["workers"], fmt_duration(r["wall_s"]), fmt_duration(r["cpu_s"]),
                     fmt_duration(r["cpu_s"] / r["workers"]),
                     fmt_duration(e.get("estimate_s")), r.get("measured_at", "")])
    out += ["Run with `engine.executor.execute` on a `LocalExecutor`, as `slt run-plan` runs it. "
            "CPU / workers is what the plan would take on otherwise idle cores.", ""]
    out += _table(["plan", "runs", "run fresh", "statuses", "workers", "wall (" + M + ")",
                   "CPU of all runs (" + M + ")", "CPU / workers", "estimate (" + X + ", section 3)",
                   "finished"], rows)
    return out


def accuracy_section(data: dict) -> list[str]:
    runs = data.get("runs", {})
    rows = []
    order = {"smoke": 0, "fast": 1, "paper": 2}
    rows_in = sorted(data.get("accuracy", []), key=lambda a: (order.get(a["profile"], 9), a.get("test", "ucs"),
                                                             a["seed"], a["rate_factor"]))
    for a in rows_in:
        r = runs.get(a["run"]) or {}
        mac = r.get("macro", {}) or {}
        p = runs.get(a.get("packing")) if a.get("packing") else None
        elastic = a.get("test") == "ucs-elastic"
        rows.append([a["profile"] + (" (elastic only)" if elastic else ""), a["seed"], f"{a['rate_factor']:g}", r.get("n_disks", "n/a"), r.get("status", "n/a"),
                     "—" if elastic else _f(mac.get("fc"), 2, 1e-6), _f(mac.get("E"), 2, 1e-9), _f(mac.get("nu"), 3),
                     r.get("steps", "n/a"), _f(r.get("wall_script_s")),
                     _f(r.get("cpu_s")) if _timed(r) else "not timed",
                     _f(p.get("cpu_s")) if p and _timed(p) else ("cached" if p else "none")])
    out = ["## 5. Accuracy vs time: UCS of table 3's model (" + M + ")", "",
           "σcn 20 MPa, τcs 50 MPa, kk 3.5, E_c 10 GPa, μ 1.7, Rmin 0.2 mm, Rmax/Rmin 1.67, porosity 0.16. "
           "fc = peak stress; E secant 20–50 % of the peak; ν from the bulk strains (docs: engine/parse.py). "
           "Rate ×k multiplies the loading rate (`numerics.rate_factor`; 1 = the quasi-static default of "
           f"{TRANSITS_TO_PEAK:g} wave transits to the estimated peak, scenes.TRANSITS_TO_PEAK). Seeds at smoke show the scatter of small specimens: "
           "a profile's accuracy is its difference from the larger specimen, to be read against that scatter. "
           "Times are CPU seconds of the test run (the packing's separately).", ""]
    out += _table(["profile", "seed", "rate ×", "disks", "status", "fc MPa", "E GPa", "ν", "steps",
                   "wall s", "CPU s", "packing CPU s"], rows)
    summary = accuracy_summary(data)
    if summary:
        out += [""] + summary
    return out


def engine_section(data: dict) -> list[str]:
    cur = data.get("current_templates", {})
    raw = data.get("current_templates_raw", {})  # a result made before hashes left comments out holds this
    runs = data.get("runs", {})
    shown = {}  # the runs the tables above show (older, superseded measurements stay in the json only)
    for profile, kinds in data.get("kinds", {}).items():
        for label, keys in kinds.items():
            shown[keys["run"]] = f"{profile} {label}"
            if keys.get("packing"):
                shown[keys["packing"]] = f"{profile} {label} packing"
    for a in data.get("accuracy", []):
        shown.setdefault(a["run"], f"{a['profile']} ucs rate x{a['rate_factor']:g} seed {a['seed']}")
    stale = {}
    for key, what in shown.items():
        r = runs.get(key) or {}
        t = _template_of(r)
        if r.get("template_hash") and cur.get(t) and r["template_hash"] not in (cur[t], raw.get(t)):
            stale.setdefault(t, 0)
            stale[t] += 1
    out = ["## 6. Engine state", ""]
    if stale:
        out.append("The templates changed after some of these measurements (template hash of the run's "
                   "result file ≠ the template now), so those runs' keys are no longer the ones `slt` would "
                   "use and their costs describe the engine as it was: "
                   + ", ".join(f"{t}: {n} run(s)" for t, n in sorted(stale.items()))
                   + ". Rerun `make bench` to measure the current engine (finished runs of unchanged "
                   "templates are reused).")
    else:
        out.append("Every measured run was made with the templates as they are now (template hashes match).")
    out += ["", "Template hashes now: " + ", ".join(f"`{t}` {h[:12] if h else 'n/a'}" for t, h in sorted(cur.items()))]
    return out


def markdown(data: dict) -> str:
    lines = ["# Benchmarks: what slt's runs cost, and what accuracy costs in time", "",
             "Written by `make bench` (`benchmarks/run.py --out docs/benchmarks.md`); every number says "
             "whether it was **measured** here or **extrapolated** from measurements. Rerunning reuses "
             "finished runs of the benchmark folder with their recorded timings (`--fresh` measures "
             "everything again in a new folder).", "", "## Conditions", ""]
    lines += machine_lines(data)
    for section in (kinds_section, model_section, plans_section, measured_plans_section,
                    accuracy_section, engine_section):
        lines += [""] + section(data)
    return "\n".join(lines) + "\n"
