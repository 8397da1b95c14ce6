"""The verdict of a calibration in plain words: how many targets were met, why each other one was not, and
what to do next at this profile.  report.md opens with it and the terminal summary says the same.

Reads only the report object (``summary.report_object``, SI) plus the report's own paths; pure.  The loop's
reasons (``targets[..].why``) stay in report.json and the solver path; here each miss is said in the
user's terms: what the model reaches, what in the input or options would change it.
"""

from __future__ import annotations

import math

from ..equations import mohr_coulomb

NEXT_PROFILE = {"smoke": "fast", "fast": "paper"}
SHORT = {"sigma_t": "σt", "fc": "fc", "E": "E", "nu": "ν", "c": "c", "phi": "φ"}


def label(name: str) -> str:
    if name.startswith("triaxial@"):
        return f"σ1 at σ3 {name.split('@')[1].replace('MPa', ' MPa')}"
    return SHORT.get(name, name)


def _pct(x: float) -> str:
    return f"{x * 100:+.1f}%"


def fc_sigma_t_reach(doc: dict) -> dict | None:
    """The fc/sigma_t the contact-bond model reaches (the measured map of reach.py at the profile, and what
    this calibration's own sets gave), the lab's ratio, and whether a bond range would reach it."""
    lab = doc.get("lab") or {}
    if not lab.get("sigma_t") or not lab.get("fc"):
        return None
    ratio = lab["fc"] / lab["sigma_t"]
    profile = doc.get("settings", {}).get("profile", "fast")
    from . import levers, reach
    plain = levers.FC_SIGMA_T_AT_GAMMA0
    top, top_gamma, with_range = plain, 0.0, None
    try:
        c = reach.choose(ratio, profile, plain)
    except (OSError, KeyError, ValueError):  # no map, or one of another shape: the plain CBM's number
        c = None
    if c is not None and math.isfinite(c.largest):
        top, top_gamma = max(top, c.largest), c.largest_gamma if c.largest > top else 0.0
        if c.reachable and c.gamma > 0:
            with_range = c.gamma
    seen = (doc.get("fc_over_sigma_t") or {}).get("measured_range")
    low = None
    if seen:
        low = seen[0]
        if seen[1] > top:
            top, top_gamma = seen[1], max((s["bond_range"] for s in doc["fc_over_sigma_t"]["simulated"]
                                           if s["fc_over_sigma_t"] == seen[1]), default=0.0)
    return {"lab": ratio, "largest": top, "largest_gamma": top_gamma, "smallest": low, "plain": plain,
            "gamma_needed": with_range}


def _bond_range_setting(doc: dict):
    return doc.get("settings", {}).get("bond_range", 0.0)


def _before(doc: dict, name: str) -> list[str]:
    """The targets before ``name`` in the priority that the model keeps (not given up)."""
    out = []
    for n, t in doc["targets"].items():
        if n == name:
            break
        if not t.get("given_up"):
            out.append(label(n))
    return out


def _confined_slopes(doc: dict):
    """(model, lab dσ1/dσ3, gamma) of a final set with a bond range whose confined peaks grow faster with σ3
    than the lab's (beyond the tolerance), from the UCS and the triaxial peaks; None otherwise."""
    fin, lab, tol = doc.get("final") or {}, doc.get("lab") or {}, doc["settings"]["tolerance"]
    gamma = (fin.get("micro") or {}).get("bond_range") or 0.0
    tri = [x for x in fin.get("triaxial") or [] if x.get("sigma1_peak")]
    fc_sim = (doc["targets"].get("fc") or {}).get("simulated")
    if not gamma or not tri or not lab.get("fc") or not fc_sim:
        return None
    s3 = [0.0] + [x["confining"] for x in tri]
    model = mohr_coulomb(s3, [fc_sim] + [x["sigma1_peak"] for x in tri])[1]
    ours = mohr_coulomb(s3, [lab["fc"]] + [x["peak_lab"] for x in tri])[1]
    return (model, ours, gamma) if model > ours * (1 + tol) else None


def reason(doc: dict, name: str) -> str:
    """Why target ``name`` was not met, in plain words, with what would change it."""
    t = doc["targets"][name]
    tol = doc["settings"]["tolerance"]
    if t.get("simulated") is None:
        return "not simulated: a run of the final set failed (see the runs appendix)"
    err = t["error"]
    missed = f"missed by {_pct(err)} (tolerance ±{tol * 100:g}%)"
    before = _before(doc, name)
    first = ", ".join(before) or "nothing"
    if t.get("given_up") and t["kind"] in ("sigma_t", "fc"):
        r = fc_sigma_t_reach(doc)
        other = "fc" if t["kind"] == "sigma_t" else "σt"
        if r:
            plain_top = max([r["plain"]] + [x["fc_over_sigma_t"] for x in (doc.get("fc_over_sigma_t") or {})
                                            .get("simulated", []) if not x["bond_range"]])
            if not _bond_range_setting(doc) and r["lab"] > plain_top:
                at = f" (the measured map reaches it at γ ≈ {r['gamma_needed']:g})" if r["gamma_needed"] else ""
                return (f"{missed}: the plain contact-bond model (bond range 0) reaches fc/σt ≤ {plain_top:.3g}; "
                        f"your rock has {r['lab']:.3g}. A bond range raises it{at}: rerun with --bond-range auto")
            if r["lab"] > r["largest"] * (1 + tol):
                where = f" (at bond range γ {r['largest_gamma']:g})" if r["largest_gamma"] else ""
                return (f"{missed}: this model reaches fc/σt ≤ {r['largest']:.3g}{where}; your rock has "
                        f"{r['lab']:.3g}. No lever of the contact-bond model closes that gap: σt and fc cannot "
                        f"both be met" + (f"; {other} came first in options.priority" if other in before else ""))
            if r["smallest"] is not None and r["lab"] < r["smallest"] / (1 + tol):
                return (f"{missed}: the sets run give fc/σt ≥ {r['smallest']:.3g}; your rock has {r['lab']:.3g}, "
                        f"lower than this model gives at these bounds")
    steep = _confined_slopes(doc) if t["kind"] == "triaxial" and (t.get("given_up") or t.get("traded")) else None
    if steep:
        model, lab, gamma = steep
        names = list(doc["targets"])
        order = ("the peaks come before σt in options.priority" if "sigma_t" not in names
                 or names.index("sigma_t") > names.index(name) else "σt comes before the peaks in options.priority")
        return (f"{missed}: the bond range γ {gamma:.3g} (for fc/σt) raises the confined strength: σ1 grows "
                f"{model:.3g} MPa per MPa of σ3 in the final set, {lab:.3g} in the lab, so σt and the peaks are "
                f"not met together at this γ ({order}). options.bond_range: 0 favours the peaks and gives σt "
                "up; a larger --max-runs gives the loop room to trade them by moving γ")
    if t.get("given_up"):
        return (f"{missed}: out of the model's reach while {first} {'is' if len(before) == 1 else 'are'} met "
                f"(they come first in options.priority); put {label(name)} earlier there to favour it")
    if t.get("traded"):
        return (f"{missed}: no set met it together with {first}, which come first in options.priority; "
                f"put {label(name)} earlier there to favour it")
    spread = t.get("spread")
    if spread and t["simulated"] and abs(err) - tol <= spread / abs(t["simulated"]):
        return (f"{missed}, less than its scatter over the seeds (±{spread / abs(t['simulated']) * 100:.1f}%): "
                "more seeds (--seeds) or a larger profile decide it")
    stop = doc.get("stop_reason", "")
    if stop.startswith("run budget"):
        return f"{missed}: the run budget ran out first; rerun with a larger --max-runs (finished runs are reused)"
    if stop.startswith("max_iter"):
        return f"{missed}: the solver's iterations ran out first; rerun with a larger --max-iter (finished runs are reused)"
    return (f"{missed}: the solver found no step from the best set that improves it further (the response is "
            "flat or noisy at this profile); more seeds or a larger profile may")


def _command(doc: dict, what: str, full: bool) -> str:
    """The command line of the next step; ``full``: the paths as given (the terminal), else the file names
    only (report.md holds no machine's paths before its appendix)."""
    from pathlib import Path
    if what == "calibrate":
        f = (doc.get("input") or {}).get("file") or "FILE.yaml"
        return f"slt calibrate {f if full else Path(f).name}"
    f = (doc.get("report") or {}).get("json") or "report.json"
    return f"slt verify {f if full else Path(f).name}"


def next_step(doc: dict, missed: list[str], full: bool = False) -> str:
    """What to do next at this profile."""
    s = doc["settings"]
    profile = s["profile"]
    out_of_reach = [n for n in missed if doc["targets"][n].get("given_up")]
    fix = []
    if any("--bond-range auto" in reason(doc, n) for n in out_of_reach):
        fix.append("--bond-range auto")
    stop = doc.get("stop_reason", "")
    if stop.startswith("run budget") and missed:
        fix.append(f"--max-runs {2 * s['max_runs']}")
    if profile == "smoke":
        opts = " ".join(["--profile fast", *fix])
        return ("this smoke profile only checks the pipeline (specimens of a few hundred disks): its numbers are "
                f"not a calibration. Calibrate at fast: `{_command(doc, 'calibrate', full)} {opts}`")
    if fix:
        return f"rerun the calibration with {' '.join(fix)}: `{_command(doc, 'calibrate', full)} --profile {profile} {' '.join(fix)}`"
    if profile == "fast":
        return ("check the final set at the paper's specimen sizes: "
                f"`{_command(doc, 'verify', full)} --profile paper`")
    n = len((doc.get("final") or {}).get("seeds") or []) + 3
    return (f"the set is calibrated at the paper's specimen sizes; `{_command(doc, 'verify', full)} --profile paper "
            f"--seeds {n}` measures its seed spread further")


def verdict(doc: dict, full: bool = False) -> dict:
    """{"headline", "met", "total", "missed": {target: plain reason}, "next_step"}; ``full``: the next step's
    command with the paths as given (the terminal's), else with file names (report.md, report.json)."""
    tg = doc["targets"]
    if not doc.get("final"):
        return {"headline": "no set could be simulated: every candidate had a failed run (see the runs appendix)",
                "met": 0, "total": len(tg), "missed": {}, "next_step": "fix what the failed runs' logs say, then "
                "rerun the same command (finished runs are reused)"}
    met = [n for n, t in tg.items() if t["met"]]
    missed = [n for n, t in tg.items() if not t["met"]]
    fin = doc["final"]
    seeds = fin.get("seeds") or []
    on = f"the mean of seeds {', '.join(map(str, seeds))}" if len(seeds) > 1 else f"seed {seeds[0] if seeds else 1}"
    tol = doc["settings"]["tolerance"] * 100
    if not missed:
        head = f"all {len(tg)} targets met within ±{tol:g}% ({on}), set {fin['set']}"
    else:
        reachable = all(tg[n].get("given_up") for n in missed)
        tags = ", ".join(f"{label(n)} ({'out of reach' if tg[n].get('given_up') else 'traded' if tg[n].get('traded') else 'missed'})"
                         for n in missed)
        head = (f"{len(met)} of {len(tg)} targets met within ±{tol:g}% ({on}), set {fin['set']}"
                + ("; every target the model can reach is met" if reachable else "") + f"; not met: {tags}")
    return {"headline": head, "met": len(met), "total": len(tg),
            "missed": {n: reason(doc, n) for n in missed}, "next_step": next_step(doc, missed, full)}
