"""The report object of a calibration by simulation (report.json, ``--json``): per target lab, simulated,
error, met and why; the final set with its spread over seeds; the levers' path; every run.  SI units."""

from __future__ import annotations

from .. import __version__
from .levers import lever_value


def _pct(x: float) -> str:
    return f"{x * 100:+.0f}%"


def fc_over_sigma_t(v, best) -> dict | None:
    """What the model's fc/sigma_t is, as measured over the sets simulated and as the levers reach it."""
    seen = [(p.name, p.micro["tau_cs"] / p.micro["sigma_cn"], p.micro.get("bond_range", 0.0),
             p.values["fc"] / p.values["sigma_t"])
            for p in v.solver.points if not p.failed and p.values.get("fc") and p.values.get("sigma_t")]
    if not seen:
        return None
    lab = v.lab["fc"] / v.lab["sigma_t"]
    reach = v.solver.ratio_reach("fc", "sigma_t", best) if best is not None else None
    vals = [x[3] for x in seen]
    ratios = sorted({round(x[1], 3) for x in seen})
    gammas = sorted({round(x[2], 3) for x in seen})
    text = (f"the model's fc/sigma_t is {min(vals):.3g}-{max(vals):.3g} as simulated (tau_cs/sigma_cn "
            f"{min(ratios):.3g}-{max(ratios):.3g}, bond range {min(gammas):.3g}-{max(gammas):.3g}); the lab's is "
            f"{lab:.3g}")
    if reach:
        text += (f"; within the levers' reach the linearised model gives {reach[0]:.3g}-{reach[1]:.3g} "
                 f"(at {best.name})")
    return {"lab": lab, "simulated": [{"set": n, "strength_ratio": r, "bond_range": g, "fc_over_sigma_t": q}
                                      for n, r, g, q in seen],
            "measured_range": [min(vals), max(vals)], "reach": list(reach) if reach else None, "text": text}


def _why(t, err, met, v, res, diag, spread=None) -> str:
    """``spread``: the final set's half range over its seeds, relative to its mean."""
    tol = v.s.tolerance
    if err is None:
        return "not simulated (a run failed; see failures)"
    if met:
        return f"within ±{tol * 100:g}%"
    given = v.solver.given_up.get(t.name)
    if given:
        extra = f"; {diag['text']}" if diag and t.kind in ("sigma_t", "fc") else ""
        if "shown by" not in given:  # no run tested the prediction (the kept targets were never all met)
            return (f"given up on a prediction no run has tested (priority {', '.join(v.names)}): {given}{extra}; "
                    "a larger options.max_runs lets the calibration try it")
        return f"out of reach, given up (priority {', '.join(v.names)}): {given}{extra}"
    traded = v.solver.traded.get(t.name)
    if traded:
        return f"missed by {_pct(err)}, traded by priority ({', '.join(v.names)}): {traded}; {res.stop_reason}"
    if spread and abs(err) - tol <= spread:
        # the miss is smaller than the seeds' scatter: the mean is not known to within the miss
        seeds = ", ".join(map(str, res.final.seeds))
        return (f"missed by {_pct(err)}, less beyond the tolerance than its seeds' spread (±{spread * 100:.1f}% "
                f"over seeds {seeds}): more seeds (options.seeds) or a larger profile decide it; {res.stop_reason}")
    return f"missed by {_pct(err)}: {res.stop_reason}"


def targets_table(v, res, diag) -> dict:
    fin = res.final
    out = {}
    for t in v.solver.targets:
        sim = fin.values.get(t.name) if fin is not None else None
        err = None if sim is None else t.error(sim)
        met = err is not None and abs(err) <= v.s.tolerance
        spread = None if fin is None else fin.spread.get(t.name)
        rel = spread / abs(sim) if spread and sim else None
        out[t.name] = {"kind": t.kind, "lab": t.lab, "simulated": sim, "error": err, "met": met,
                       "spread": spread, "given_up": t.name in v.solver.given_up and not met,
                       "traded": t.name in v.solver.traded and not met,
                       "why": _why(t, err, met, v, res, diag, rel)}
    return out


def _final(v, res) -> dict | None:
    p = res.final
    if p is None:
        return None
    sim = {q: p.values[q] for q in ("sigma_t", "fc", "E", "nu") if q in p.values}
    lab = v.lab
    tri = []
    for t in v.solver.targets:
        if t.kind == "triaxial":
            peak = p.values.get(t.name)
            tri.append({"confining": t.confining, "peak_lab": t.lab, "sigma1_peak": peak,
                        "error": None if peak is None else peak / t.lab - 1.0, "spread": p.spread.get(t.name),
                        "run": t.name.replace("triaxial", "biaxial")})
    micro = dict(p.micro)
    micro.setdefault("bond_range", 0.0)
    return {"set": p.name, "micro": micro, "simulated": sim,
            "errors": {q: sim[q] / lab[q] - 1.0 for q in sim if lab.get(q)},
            "spread": dict(p.spread), "seeds": list(p.seeds),
            "by_seed": {str(k): dict(s) for k, s in v.trials[p.name].by_seed.items() if k in p.seeds},
            "triaxial": tri, "within_tolerance": res.converged}


def at_bounds(active, fin, frozen=()) -> list[str]:
    """A warning per lever of the final set that sits on its bound: what it serves may want more than the
    model gives there (e.g. the sandstone at smoke ended at mu 5.0, its upper bound).  A frozen lever
    (``bond_range: auto`` never freed) and a bond range of 0 (the plain CBM, not a limit) are no such case."""
    out = []
    for lv in active if fin is not None else ():
        if lv.name in frozen:
            continue
        v = lever_value(fin.micro, lv.name)
        for side, b in (("lower", lv.lo), ("upper", lv.hi)):
            if side == "lower" and lv.name == "bond_range":
                continue
            if abs(lv.to_x(v) - lv.to_x(b)) <= 0.01 * (1 if lv.log else lv.hi - lv.lo):
                out.append(f"the final set's {lv.name} {v:.4g} is at its {side} bound ({lv.lo:.4g}-{lv.hi:.4g}): "
                           f"what it moves ({lv.tied_to}) may want more than the model gives within the bounds")
    return out


def _trials(v) -> list[dict]:
    return trials_of(v, v.solver)


def trials_of(v, solver) -> list[dict]:
    """The sets of ``solver`` (the target profile's, or an approach's cheaper one) with their runs."""
    out = []
    for p in solver.points:
        t = v.trials[p.name]
        out.append({"name": p.name, "origin": t.origin, "base": p.base, "micro": p.micro,
                    "levers": {lv.name: lever_value(p.micro, lv.name) for lv in solver.levers},
                    "simulated": dict(p.values), "spread": dict(p.spread), "seeds": list(p.seeds),
                    "errors": {tg.name: tg.error(p.values[tg.name]) for tg in solver.targets
                               if tg.name in p.values},
                    "failed": p.failed, "by_seed": {str(k): s for k, s in t.by_seed.items()}, "runs": t.runs})
    return out


def runs_text(doc: dict) -> str:
    """The runs against their budget, per profile when an approach ran at a cheaper one (its own budget)."""
    c, s = doc["counts"], doc["settings"]
    by = c.get("by_profile") or {}
    if len(by) <= 1:
        return f"{c['runs']} of a budget of {c['budget']}"
    budget = {p: s.get("approach_runs") if p == s.get("approach") else c["budget"] for p in by}
    return f"{c['runs']}: " + ", ".join(f"{v['runs']} at {p} (budget {budget[p]})" for p, v in by.items())


def by_profile(records) -> dict:
    """profile -> {runs, launched, seconds}: the distinct runs at each specimen profile and the time they
    took (their result files' wall_time, the run's own clock)."""
    out: dict = {}
    for r in records:
        c = out.setdefault(r.get("profile") or "?", {"runs": 0, "launched": 0, "seconds": 0.0})
        c["runs"] += 1
        c["launched"] += 0 if r["cached"] else 1
        c["seconds"] += float(r.get("wall_time") or 0.0)
    return out


def report_object(v, res) -> dict:
    s = v.s
    best = res.final
    diag = fc_over_sigma_t(v, best)
    tgt = targets_table(v, res, diag)
    runs = [{"set": t.name, "test": label, **rec} for t in v.trials.values() for label, rec in t.runs.items()]
    distinct = list(v.records.values())
    launched = sum(1 for r in distinct if not r["cached"])
    gave_up = [n for n, x in tgt.items() if x["given_up"] and not x["met"]]
    return {
        "name": v.inp.name, "mode": "verified", "tables": v.start.tables,
        "settings": s.as_dict(), "lab": v.lab,
        "status": "ok" if not v.failures else "failed",
        "converged": res.converged, "stop_reason": res.stop_reason,
        "diagnosis": None if res.converged or not gave_up else "; ".join(tgt[n]["why"] for n in gave_up),
        "fc_over_sigma_t": diag,
        "targets": tgt,
        "final": _final(v, res),
        "levers": [{"name": lv.name, "lo": lv.lo, "hi": lv.hi, "tied_to": lv.tied_to,
                    "frozen": lv.name in v.solver.frozen} for lv in v.solver.levers],
        "events": list(v.solver.events),
        "iterations": res.log,
        "trials": _trials(v),
        "runs": runs,
        "counts": {"runs": len(distinct), "launched": launched, "cached": len(distinct) - launched,
                   "failed": len(v.failures), "budget": s.max_runs, "iterations": res.iterations,
                   "by_profile": by_profile(distinct)},
        "failures": v.failures,
        "warnings": list(v.start.warnings) + at_bounds(v.solver.levers, res.final, v.solver.frozen),
        "versions": {"slt": __version__,
                     "yade": next((r["yade_version"] for r in distinct if r.get("yade_version")), None)},
        "analytic": v.start.as_dict(),
    }

