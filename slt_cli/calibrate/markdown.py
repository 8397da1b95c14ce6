"""report.md of a calibration by simulation, pasteable into a report.

The summary block comes first: the rock, the final set, one row per target (lab, simulated, error, met),
the profile with its specimen sizes and disk counts, the slt and YADE versions and how to cite.  No
absolute paths or run keys appear before the runs appendix at the end; no table is wider than 10 columns.
Reads only the report object (``summary.report_object``, SI) and shows MPa, GPa and mm.
"""

from __future__ import annotations

import math
import textwrap

from ..units import fmt_gpa, fmt_mm, fmt_mpa
from .summary import runs_text

CITATION = ("Miao L., Liu X., Fu Y., Zhou X., Guo X. (2025). Calibration method for microscopic parameters in "
            "particle flow code models for rock-like materials: semi-analytical lookup table approach. "
            "Chinese Journal of Geotechnical Engineering 2025(6), 1259-1269. doi:10.11779/CJGE20231229")
TESTS = {"brazilian": "Brazilian", "ucs": "UCS", "biaxial": "biaxial"}


def _fmt(kind: str, x: float | None) -> str:
    if x is None:
        return "—"
    if kind == "E":
        return f"{x / 1e9:.3f} GPa"
    if kind == "nu":
        return f"{x:.3f}"
    if kind == "phi":
        return f"{math.degrees(x):.1f}°"
    return f"{x / 1e6:.2f} MPa"


def _label(name: str) -> str:
    if name.startswith("triaxial@"):
        return f"σ1 peak at σ3 {name.split('@')[1].replace('MPa', ' MPa')}"
    return {"sigma_t": "σt (Brazilian)", "fc": "fc (UCS)", "E": "E", "nu": "ν", "c": "c (biaxial)",
            "phi": "φ (biaxial)"}.get(name, name)


def seeds_text(seeds) -> str:
    """What a set's numbers are: 'seed 1' or 'mean of seeds 1, 2'."""
    seeds = list(seeds or [1])
    return f"seed {seeds[0]}" if len(seeds) == 1 else f"mean of seeds {', '.join(map(str, seeds))}"


def target_rows(doc: dict) -> list[list[str]]:
    """[target, lab, simulated (mean ± spread), error, met/why] per target, priority order."""
    on = seeds_text((doc.get("final") or {}).get("seeds"))
    rows = [["target", "lab", f"simulated ({on})", "error", "met"]]
    for name, t in doc["targets"].items():
        sim = _fmt(t["kind"], t["simulated"])
        if t["simulated"] is not None and t.get("spread"):
            sim += f" ± {_fmt(t['kind'], t['spread']).split()[0]}"
        err = "—" if t["error"] is None else f"{t['error'] * 100:+.1f}%"
        rows.append([_label(name), _fmt(t["kind"], t["lab"]), sim, err,
                     "yes" if t["met"] else ("no (given up)" if t["given_up"] else
                                             "no (traded by priority)" if t.get("traded") else "no")])
    return rows


def final_set_text(m: dict) -> str:
    g = m.get("bond_range", 0.0)
    return (f"Rmin {fmt_mm(m['rmin'])}, Rmax/Rmin {m['ratio']:g}, sigma_cn {fmt_mpa(m['sigma_cn'])}, "
            f"tau_cs {fmt_mpa(m['tau_cs'])} (ratio {m['tau_cs'] / m['sigma_cn']:.3g}), kk {m['kk']:.4g}, "
            f"E_c {fmt_gpa(m['E_c'])}, mu {m['mu']:.4g}, bond range {g:g}")


def _table(rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])] + [
        "| " + " | ".join(r) + " |" for r in rows[1:]]


def _micro_rows(m: dict) -> list[list[str]]:
    return [["Rmin", "Rmax/Rmin", "σcn", "τcs", "τcs/σcn", "kk = kn/ks", "E_c", "μ", "bond range γ"],
            [fmt_mm(m["rmin"]), f"{m['ratio']:g}", fmt_mpa(m["sigma_cn"]), fmt_mpa(m["tau_cs"]),
             f"{m['tau_cs'] / m['sigma_cn']:.3g}", f"{m['kk']:.4g}", fmt_gpa(m["E_c"]), f"{m['mu']:.4g}",
             f"{m.get('bond_range', 0.0):g}"]]


def _lab_line(doc: dict) -> str:
    lab = doc["lab"]
    tri = ", ".join(f"σ1 {t['peak'] / 1e6:g} MPa at σ3 {t['confining'] / 1e6:g} MPa" for t in lab["triaxial"])
    mc = "".join([f", c {lab['c'] / 1e6:g} MPa" if "c" in lab else "",
                  f", φ {math.degrees(lab['phi']):g}°" if "phi" in lab else ""])
    return (f"σt {lab['sigma_t'] / 1e6:g} MPa, UCS {lab['fc'] / 1e6:g} MPa, E {lab['E'] / 1e9:g} GPa, "
            f"ν {lab['nu']:g}{mc}" + (f"; triaxial: {tri}" if tri else ""))


def specimens(doc: dict) -> list[str]:
    """One line per test kind of the final set: specimen size and disk count (first seed)."""
    fin = doc.get("final") or {}
    trial = next((t for t in doc["trials"] if t["name"] == fin.get("set")), None)
    out, seen = [], set()
    for label, rec in (trial or {}).get("runs", {}).items():
        kind = rec.get("kind")
        if kind in seen or rec.get("status") != "ok" or not rec.get("size"):
            continue
        seen.add(kind)
        w, h = rec["size"]
        shape = f"disc ⌀ {w * 1e3:g} mm" if kind == "brazilian" else f"{w * 1e3:g} × {h * 1e3:g} mm"
        n = rec["macro"].get("n_disks")
        out.append(f"{TESTS.get(kind, kind)} {shape}" + (f", {int(n)} disks" if n else ""))
    return out


def summary_block(doc: dict) -> list[str]:
    s, c = doc["settings"], doc["counts"]
    fin = doc.get("final")
    out = [f"# Calibration of {doc['name']} (contact-bond model, YADE)", ""] + verdict_block(doc) + [
           "## Summary", "",
           f"- **Rock**: {doc['name']} — lab {_lab_line(doc)}.",
           f"- **Tolerance** ±{s['tolerance'] * 100:g}% on every target, judged on the mean of "
           f"{len((fin or {}).get('seeds') or [1])} packing seed(s); the solver stopped: {doc['stop_reason']}.", ""]
    if fin:
        out += ["**Final micro-parameters** (set `" + fin["set"] + "`):", ""] + _table(_micro_rows(fin["micro"]))
        out += ["", f"**Targets** (simulated: {seeds_text(fin.get('seeds'))} ± half the range over the seeds; "
                "error = sim/lab − 1):", ""]
        out += _table(target_rows(doc)) + [""]
    else:
        out += ["No set could be simulated; see the runs appendix.", ""]
    sizes = "; ".join(specimens(doc)) or "no finished run"
    out += [f"- **Profile** `{s['profile']}`: {sizes}; seeds {', '.join(map(str, s['seeds']))}.",
            f"- **Runs**: {runs_text(doc)}, {c['iterations']} solver iteration(s); "
            f"tables `{doc['tables']}`.",
            f"- **Software**: slt {doc.get('versions', {}).get('slt', '?')}, YADE "
            f"{doc.get('versions', {}).get('yade', '?')}.",
            f"- **Cite**: {CITATION}; and slt itself (CITATION.cff)."] + take_away(doc) + [""]
    return out


def verdict_block(doc: dict) -> list[str]:
    """The verdict, each missed target's plain reason, the next step and the sanity notes (report.md's top)."""
    from .sanity import notes
    from .verdict import label, verdict
    v = doc.get("verdict") or verdict(doc)
    out = ["## Verdict", "", f"**{v['headline'][0].upper() + v['headline'][1:]}.**", ""]
    out += [_wrap(f"- {label(n)}: {why}.") for n, why in v["missed"].items()]
    out += [_wrap(f"- **Next step**: {v['next_step']}.")]
    out += [_wrap(f"- **Check**: {n}.") for n in (doc.get("sanity") if "sanity" in doc else notes(doc))]
    return out + [""]


def _wrap(text: str) -> str:
    return textwrap.fill(text, width=110, subsequent_indent="  ", break_on_hyphens=False, break_long_words=False)


def take_away(doc: dict) -> list[str]:
    """What the export files in the report folder are, and which of the report's numbers the YADE script
    reproduces (the mean over the seeds, and each seed)."""
    ex = doc.get("export") or {}
    files, skipped = ex.get("files") or {}, ex.get("skipped") or {}
    if not files and not skipped:
        return []
    seeds = ", ".join(map(str, (doc.get("final") or {}).get("seeds") or []))
    what = {"json": "`micro.json` (the final set in SI with units; the simulated values: the mean above and each seed's)",
            "yade": f"`final_set_yade.py` (without slt: reruns the final set's UCS on seeds {seeds} and prints each "
                    "seed's fc and E and their mean, which is the fc and E of the table above)",
            "pfc2d": "`final_set_pfc2d.txt` (PFC2D linear contact bond commands, not tested in PFC)"}
    out = ["- **Take away** (this folder): " + "; ".join(what[k] for k in what if k in files) + "."]
    if skipped:  # the reasons may name this machine's paths: they stay in report.json
        names = {"json": "micro.json", "yade": "final_set_yade.py", "pfc2d": "final_set_pfc2d.txt"}
        out.append(f"- Not written: {', '.join(names[k] for k in skipped)} (why: `export.skipped` in report.json).")
    return out


def _path_rows(doc: dict) -> tuple[list[list[str]], list[list[str]]]:
    """The levers' path and the errors of every set, as two tables (one would be 15+ columns wide)."""
    names = list(doc["targets"])
    levers = [lv["name"] for lv in doc["levers"]]
    lev = [["set", "from"] + levers]
    err = [["set", "values of"] + [_label(n).split(" (")[0] for n in names]]
    for t in doc["trials"]:
        vals = []
        for n in levers:
            v = t["levers"].get(n)
            vals.append("—" if v is None else fmt_mpa(v) if n == "sigma_cn" else fmt_gpa(v) if n == "E_c"
                        else f"{v:.4g}")
        lev.append([t["name"], t["base"] or "analytic"] + vals)
        err.append([t["name"] + (" (failed)" if t["failed"] else ""), seeds_text(t.get("seeds"))] + [
            "—" if n not in t["errors"] else f"{t['errors'][n] * 100:+.1f}%" for n in names])
    return lev, err


def render(doc: dict, analytic_text: str = "") -> str:
    out = summary_block(doc)
    out += ["## Solver path", "",
            "Each iteration moves every lever together (bounded least squares on the log errors, secant "
            "Jacobian seeded from the SLT relations).", ""]
    lev, err = _path_rows(doc)
    out += _table(lev) + ["", "Errors of each set (sim/lab − 1; a set run on several seeds: the mean over them, "
                          "as the solver judged it):", ""] + _table(err) + [""]
    for name, t in doc["targets"].items():
        if not t["met"]:  # the solver's own account, beside the verdict's plain words
            out.append(_wrap(f"- {_label(name)}, the solver's reason: {t['why']}."))
    for e in doc.get("events", []):
        out.append(f"- {e}")
    for it in doc.get("iterations", []):
        if it.get("given_up"):
            out.append(f"- {it['stage']}: given up " + "; ".join(f"{k} ({v})" for k, v in it["given_up"].items()))
            break
    if doc.get("fc_over_sigma_t"):
        out += ["", f"fc/σt: {doc['fc_over_sigma_t']['text']}."]
    out.append("")
    out += figures_section(doc)
    if doc.get("paper"):
        out += paper_section(doc["paper"])
    if analytic_text:
        out += ["## Analytic start (section 4, steps 1–5)", "", "```", analytic_text, "```", ""]
    out += runs_appendix(doc)
    return "\n".join(out)


def figures_section(doc: dict) -> list[str]:
    """The figures written beside report.md, each with one line on what it shows."""
    figs = doc.get("figures") or {"figure": doc.get("figure"), "tradeoff_figure": doc.get("tradeoff_figure")}
    fin = (doc.get("final") or {}).get("set", "")
    seeds = seeds_text((doc.get("final") or {}).get("seeds"))
    what = {"envelope": ("Strength envelope", f"σ1 against σ3: the lab's UCS and triaxial peaks (squares) and the "
                         f"final set's ({seeds}; bars: the seeds' range), with each side's Mohr–Coulomb line."),
            "final_curves": ("Final set: UCS and Brazilian curves", f"set {fin} on every seed, with the lab's E "
                             "(dotted), UCS and σt (dashed)."),
            "figure": ("UCS curves of every set", "the first seed of each set tried; the final set in bold black."),
            "tradeoff_figure": ("Trade-off", "σt error against fc error of every set tried: what the levers "
                                "traded.")}
    out = []
    for key, (title, text) in what.items():
        if figs.get(key):
            out += [f"## {title}", "", text, "", f"![{title}]({figs[key]})", ""]
    cracks = doc.get("crack_figures") or {}
    if cracks:
        out += ["## Crack patterns", "", f"The final set's runs on their first seed: the disks, a crack for each "
                "broken bond (red: tension, blue: shear) at the peak and at the end, beside the curve "
                "(`slt plot RESULT.h5` draws any run).", ""]
        for label, png in cracks.items():
            out += [f"![{label}]({png})", ""]
    return out


def paper_section(p: dict) -> list[str]:
    rows = [["set", "σcn", "τcs", "kk", "E_c", "σt err", "fc err", "E err", "ν err"]]
    for name in ("set1", "set2", "set3"):
        r = p["table14"][name]
        m, e = r["micro"], r["errors"]
        rows.append([f"paper {name}", fmt_mpa(m["sigma_cn"]), fmt_mpa(m["tau_cs"]), f"{m['kk']:.4g}",
                     fmt_gpa(m["E_c"])] + ["—" if e.get(q) is None else f"{e[q] * 100:+.1f}%"
                                           for q in ("sigma_t", "fc", "E", "nu")])
    return ["## The paper's table 14 (PFC2D)", ""] + _table(rows) + [""] + [f"- {n}" for n in p["notes"]] + [""]


def runs_appendix(doc: dict) -> list[str]:
    s = doc["settings"]
    out = ["## Appendix: runs", "", f"Runs folder `{s['out']}`; every run is keyed by the hash of its spec and "
           "is reused by a rerun.", "", "| set | test | status | reused | wall time/s | key | reason |",
           "|---|---|---|---|---|---|---|"]
    for r in doc["runs"]:
        out.append(f"| {r['set']} | {r['test']} | {r['status']} | {'yes' if r['cached'] else 'no'} | "
                   f"{r['wall_time']:.1f} | `{r['key']}` | {r['reason'] or ''} |")
    out += ["", "HDF5 results:", ""] + [f"- `{r['key']}`: `{r['path']}`" for r in doc["runs"] if r.get("path")]
    return out + [""]
