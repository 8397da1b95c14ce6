"""``slt verify``'s arithmetic: the final set of a report, every lever included, as the Brazilian, UCS and
each biaxial test at another profile and seeds; per target the lab's, the report's and the verified value
with the seeds' spread.  Each run's spec is the one ``slt run`` and ``slt calibrate`` build for the same set
(``scenes.test_spec`` of every micro-parameter), so a run already made is found by its key.  SI units.
"""

from __future__ import annotations

import numpy as np

from . import levers as L


def tests(doc: dict) -> list[tuple[str, str, float]]:
    """(label, kind, confining) of the set's runs on one seed: what the report's targets need."""
    names = set(doc["targets"])
    out = []
    if "sigma_t" in names:
        out.append(("brazilian", "brazilian", 0.0))
    if {"fc", "E", "nu"} & names or not out:
        out.append(("ucs", "ucs", 0.0))
    out += [(L.triaxial_name(t["confining"]).replace("triaxial", "biaxial"), "biaxial", t["confining"])
            for t in doc["lab"].get("triaxial", [])]
    return out


def specs(doc: dict, micro: dict, profile: str, seeds) -> list[tuple[str, str, int, dict]]:
    """(label, kind, seed, spec) of every run."""
    from ..engine import scenes
    out = []
    for seed in seeds:
        for label, kind, conf in tests(doc):
            loading = {"confining": conf} if kind == "biaxial" else {}
            out.append((f"{label} seed {seed}", kind, seed,
                        scenes.test_spec(kind, dict(micro), loading, profile=profile, seed=seed)))
    return out


def values(doc: dict, macros: dict) -> dict:
    """{seed: {target: value}} from {(kind, confining, seed): macro properties} (as a calibration reads them)."""
    by_seed: dict = {}
    for (kind, conf, seed), m in macros.items():
        by_seed.setdefault(seed, {}).update(L.run_values(kind, conf, m))
    for vals in by_seed.values():
        L.add_mohr_coulomb(vals, doc["lab"].get("triaxial", []))
    return by_seed


def table(doc: dict, by_seed: dict) -> dict:
    """Per target: lab, report (its mean), verified (mean over the seeds), spread (half range), error."""
    out = {}
    for name, t in doc["targets"].items():
        got = [v[name] for v in by_seed.values() if name in v]
        mean = float(np.mean(got)) if got else None
        out[name] = {"kind": t["kind"], "lab": t["lab"], "report": t.get("simulated"), "verified": mean,
                     "spread": (max(got) - min(got)) / 2 if got else None,
                     "error": None if mean is None or not t["lab"] else mean / t["lab"] - 1.0,
                     "by_seed": {str(s): v.get(name) for s, v in by_seed.items()}}
    return out


def render(res: dict) -> str:
    from .markdown import _fmt, _table, seeds_text
    from .verdict import label
    rows = [["target", "lab", f"report ({res['report_profile']}, {seeds_text(res['report_seeds'])})",
             f"verified ({res['profile']}, {seeds_text(res['seeds'])})", "error vs lab"]]
    for name, t in res["targets"].items():
        ver = _fmt(t["kind"], t["verified"])
        if t["verified"] is not None and t["spread"]:
            ver += f" ± {_fmt(t['kind'], t['spread']).split()[0]}"
        rows.append([label(name), _fmt(t["kind"], t["lab"]), _fmt(t["kind"], t["report"]), ver,
                     "—" if t["error"] is None else f"{t['error'] * 100:+.1f}%"])
    out = [f"# Verification of {res['name']}: final set {res['set']} at profile {res['profile']}", "",
           f"Every micro-parameter of the report's final set; verified: {seeds_text(res['seeds'])} ± half the range "
           "over the seeds.", ""] + _table(rows) + [""]
    out += [f"- {r['test']}: {r['status']}" + (f" ({r['reason']})" if r["reason"] else "") + f", `{r['key']}`"
            for r in res["runs"]]
    return "\n".join(out) + "\n"
