"""report.md of a verified calibration: the steps, table 14's layout with errors, the final set, the runs.

Reads only the report object of ``verify.py`` (SI) and shows MPa, GPa and mm.
"""

from __future__ import annotations

import textwrap

from ..units import fmt_gpa, fmt_mm, fmt_mpa


def _num(x, scale: float, digits: int) -> str:
    return "—" if x is None else f"{x / scale:.{digits}f}"


def _err(e) -> str:
    return "—" if e is None else f"{e * 100:+.1f}"


def _code(x) -> str:
    return "—" if x is None else f"`{x}`"


def _tri_label(c: float) -> str:
    return f"σ1 at σ3 {c / 1e6:g} MPa"


def table14_layout(rows: list[dict], confinings: list[float]) -> list[str]:
    """Rows ``{label, micro|None, simulated, errors, triaxial: {confining: (value, err)}}`` as markdown."""
    head = ["set", "Rmin/mm", "Rmax/Rmin", "σcn/MPa", "kk", "E_c/GPa", "τcs/MPa", "μ",
            "σt/MPa", "err %", "fc/MPa", "err %", "E/GPa", "err %", "ν", "err %"]
    for c in confinings:
        head += [f"{_tri_label(c)}/MPa", "err %"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        m, s, e = r.get("micro"), r.get("simulated", {}), r.get("errors", {})
        cells = [r["label"]]
        if m:
            cells += [f"{m['rmin'] * 1e3:g}", f"{m['ratio']:g}", _num(m["sigma_cn"], 1e6, 3), f"{m['kk']:.4g}",
                      _num(m["E_c"], 1e9, 3), _num(m["tau_cs"], 1e6, 3), f"{m['mu']:g}"]
        else:
            cells += ["—"] * 7
        cells += [_num(s.get("sigma_t"), 1e6, 2), _err(e.get("sigma_t")), _num(s.get("fc"), 1e6, 2),
                  _err(e.get("fc")), _num(s.get("E"), 1e9, 3), _err(e.get("E")),
                  "—" if s.get("nu") is None else f"{s['nu']:.3f}", _err(e.get("nu"))]
        tri = r.get("triaxial", {})
        for c in confinings:
            v, er = tri.get(c, (None, None))
            cells += [_num(v, 1e6, 2), _err(er)]
        out.append("| " + " | ".join(cells) + " |")
    return out


def _ours_rows(doc: dict) -> list[dict]:
    lab = doc["lab"]
    rows = [{"label": f"lab ({doc['name']})", "micro": None,
             "simulated": {k: lab[k] for k in ("sigma_t", "fc", "E", "nu")}, "errors": {},
             "triaxial": {t["confining"]: (t["peak"], None) for t in lab["triaxial"]}}]
    final = (doc.get("final") or {}).get("set")
    for t in doc["trials"]:
        label = t["name"] + (" (final)" if t["name"] == final else "")
        rows.append({"label": label, "micro": t["micro"], "simulated": t["simulated"], "errors": t["errors"],
                     "triaxial": {x["confining"]: (x["sigma1_peak"], x["error"]) for x in t["triaxial"]}})
    return rows


def _paper_rows(paper: dict) -> list[dict]:
    rows = []
    for name in ("set1", "set2", "set3"):
        r = paper["table14"][name]
        rows.append({"label": f"paper {name}", "micro": r["micro"], "simulated": r["simulated"],
                     "errors": r["errors"],
                     "triaxial": {c: (v, e) for c, v, e in r.get("triaxial", [])}})
    return rows


def render(doc: dict, analytic_text: str = "") -> str:
    s = doc["settings"]
    confinings = [t["confining"] for t in doc["lab"]["triaxial"]]
    out = [f"# Calibration of {doc['name']}: verified by simulation", ""]
    verdict = ("converged" if doc["converged"] else "not converged") + f" ({doc['stop_reason']})"
    out += [f"- Result: **{verdict}**; status of the runs: {doc['status']} "
            f"({doc['counts']['runs']} runs: {doc['counts']['launched']} launched, "
            f"{doc['counts']['cached']} reused, {doc['counts']['failed']} not ok).",
            *([f"- Why: {doc['diagnosis']}."] if doc.get("diagnosis") else []),
            f"- Profile `{s['profile']}`, seed {s['seed']}, tolerance ±{s['tolerance'] * 100:g}% on σt, fc and E, "
            f"at most {s['max_iter']} adjusted set(s), σcn set by {s['strength_target']}, "
            f"kk correction {'on' if s['adjust_kk'] else 'off'}, "
            f"{s['workers']} workers, tables `{doc['tables']}`, runs in `{s['out']}`.", ""]

    fin = doc.get("final")
    out += ["## Final micro-parameters", ""]
    if fin:
        m = fin["micro"]
        out += [f"Set **{fin['set']}**"
                + (" (within the tolerance)" if fin["within_tolerance"] else " (best found; outside the tolerance)")
                + ":", "",
                "| Rmin | Rmax/Rmin | σcn | τcs | τcs/σcn | kk = kn/ks | E_c | μ |", "|---|---|---|---|---|---|---|---|",
                f"| {fmt_mm(m['rmin'])} | {m['ratio']:g} | {fmt_mpa(m['sigma_cn'])} | {fmt_mpa(m['tau_cs'])} | "
                f"{m['tau_cs'] / m['sigma_cn']:.3g} | {m['kk']:.4g} | {fmt_gpa(m['E_c'])} | {m['mu']:g} |", ""]
    else:
        out += ["No set could be simulated; see the failed runs below.", ""]

    out += ["## Simulated vs lab (table 14 layout; error = sim/lab − 1 in %)", ""]
    out += table14_layout(_ours_rows(doc), confinings) + [""]
    if doc.get("paper"):
        p = doc["paper"]
        out += ["## The paper's table 14 (PFC2D) beside ours", ""]
        out += table14_layout(_paper_rows(p), confinings) + [""]
        out += [f"- {n}" for n in p["notes"]] + [""]

    out += ["## Steps", ""]
    out += ["1. Analytic start (section 4, steps 1–5): see below; the candidate sets are "
            + ", ".join(f"`{t['name']}`" for t in doc["trials"] if t["stage"] == "candidates") + "."]
    for i, st in enumerate(doc["steps"], start=2):
        out.append(textwrap.fill(f"{i}. **{st['stage']}**: {st['text']}", width=110, subsequent_indent="   "))
    out.append(f"{len(doc['steps']) + 2}. Stopped: {doc['stop_reason']}.")
    out.append("")

    out += ["## Runs", "", "| set | test | status | reused | wall time/s | key | HDF5 | reason |",
            "|---|---|---|---|---|---|---|---|"]
    for r in doc["runs"]:
        out.append(f"| {r['set']} | {r['test']} | {r['status']} | {'yes' if r['cached'] else 'no'} | "
                   f"{r['wall_time']:.1f} | {_code(r['key'])} | {_code(r['path'])} | {r['reason'] or ''} |")
    out.append("")
    if doc.get("figure"):
        out += ["## UCS stress–strain curves", "", f"![UCS curves]({doc['figure']})", ""]
    if analytic_text:
        out += ["## Analytic start", "", "```", analytic_text, "```", ""]
    return "\n".join(out)
