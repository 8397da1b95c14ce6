"""The adjusting rule: section 4's judgement after simulating sets 1 and 2, made explicit (pure functions).

The paper simulates its two analytic sets, then reasons (section 4, after table 14):
  1. fc/sigma_t of the model follows the strength ratio tau_cs/sigma_cn: keep the ratio whose simulated
     fc/sigma_t is closest to the lab's (the paper keeps 2, set 1: 50.69/4.77 = 10.6 vs 64/5.99 = 10.7);
  2. sigma_t is proportional to sigma_cn (eq. 11): scale sigma_cn by sigma_t_lab / sigma_t_sim and set
     tau_cs = ratio * sigma_cn (the paper lands on 45/90 by judgement; the rule gives ~44/88);
  3. E is proportional to E_c (eq. 16): scale E_c by E_lab / E_sim;
  4. optionally kk from nu (eq. 19) with an h_U re-estimated from the simulated nu, E_c compensated by
     eq. 16's kk-dependence when its coefficients are known.

Everything is SI.  A "simulated" dict holds ``sigma_t``, ``fc``, ``E``, ``nu`` (any may be missing when a
run failed); a "lab" dict the same names.
"""

from __future__ import annotations

import math

from .. import equations as eq
from .analytic import kk_from_nu

CHECKED = ("sigma_t", "fc", "E")  # what the tolerance applies to (section 4 fits these three)
REPORTED = ("sigma_t", "fc", "E", "nu")
STALL = 0.005
RATIO_TIE = 0.01  # fc/sigma_t scores closer than 1 % are the same strength ratio's behaviour  # a proposal within 0.5 % of a set already simulated cannot improve anything


def rel_errors(simulated: dict, lab: dict, names=REPORTED) -> dict:
    """(sim - lab)/lab per quantity present in both (table 14's "error" column, as a fraction)."""
    return {q: simulated[q] / lab[q] - 1.0 for q in names
            if simulated.get(q) is not None and lab.get(q)}


def within(errors: dict, tolerance: float, names=CHECKED) -> bool:
    """True when every checked quantity was simulated and is within +-tolerance of the lab value."""
    return all(q in errors and abs(errors[q]) <= tolerance for q in names)


def worst(errors: dict, names=CHECKED) -> float:
    """The largest |error| over the checked quantities (inf if one is missing): ranks sets."""
    vals = [abs(errors[q]) if q in errors else math.inf for q in names]
    return max(vals) if vals else math.inf


def strength_ratio(micro: dict) -> float:
    return micro["tau_cs"] / micro["sigma_cn"]


def ratio_score(simulated: dict, lab: dict) -> float | None:
    """|ln((fc/sigma_t)_sim / (fc/sigma_t)_lab)|: 0 when the model's strength ratio matches the rock's."""
    if not (simulated.get("fc") and simulated.get("sigma_t")):
        return None
    return abs(math.log((simulated["fc"] / simulated["sigma_t"]) / (lab["fc"] / lab["sigma_t"])))


def ratio_gap(sets: list[dict], lab: dict, tolerance: float) -> str | None:
    """Why sigma_t and fc cannot both be met, when no simulated set's fc/sigma_t comes near the lab's.

    Eq. 11 and eqs. 12-13 make sigma_t and fc both proportional to the bond strengths at a fixed
    tau_cs/sigma_cn, so scaling the strengths never changes fc/sigma_t: if every strength ratio tried
    misses the lab's fc/sigma_t by more than about twice the tolerance, no amount of adjusting meets both.
    """
    seen = [s["simulated"]["fc"] / s["simulated"]["sigma_t"] for s in sets
            if s["simulated"].get("fc") and s["simulated"].get("sigma_t")]
    if not seen:
        return None
    target = lab["fc"] / lab["sigma_t"]
    lo, hi = min(seen), max(seen)
    if lo / (1 + 2 * tolerance) <= target <= hi * (1 + 2 * tolerance):
        return None
    ratios = sorted({round(strength_ratio(s["micro"]), 3) for s in sets if s["simulated"].get("fc")})
    side = "below" if hi < target else "above"
    return (f"the model's fc/sigma_t is {lo:.3g}-{hi:.3g} at tau_cs/sigma_cn = "
            f"{', '.join(f'{r:g}' for r in ratios)}, {side} the lab's {target:.3g}: scaling the bond strengths "
            f"keeps fc/sigma_t, so sigma_t and fc cannot both be met; --strength-target fc matches the UCS "
            f"instead (sigma_t then off by about {target / (hi if side == 'below' else lo) - 1:+.0%})")


def choose_base(sets: list[dict], lab: dict) -> tuple[dict | None, dict]:
    """The simulated set whose fc/sigma_t best matches the lab's, and why (scores of every set).

    ``sets`` items: ``{"name", "micro", "simulated"}``.  None when no set has both sigma_t and fc.
    """
    scores = {}
    for s in sets:
        sc = ratio_score(s["simulated"], lab)
        if sc is not None:
            scores[s["name"]] = {"fc_over_sigma_t": s["simulated"]["fc"] / s["simulated"]["sigma_t"],
                                 "strength_ratio": strength_ratio(s["micro"]), "score": sc}
    why = {"lab_fc_over_sigma_t": lab["fc"] / lab["sigma_t"], "sets": scores}
    if not scores:
        return None, why
    # Sets of the same ratio score alike (the ratio is what is being chosen): among those within
    # RATIO_TIE of the best score, base the adjustment on the one closest to the lab overall.
    top = min(v["score"] for v in scores.values())
    tied = [s for s in sets if s["name"] in scores and scores[s["name"]]["score"] <= top + RATIO_TIE]
    best = min(tied, key=lambda s: worst(rel_errors(s["simulated"], lab)))["name"]  # stable: first wins
    why["chosen"] = best
    return next(s for s in sets if s["name"] == best), why


def _round(x: float, digits: int = 5) -> float:
    """Round to significant digits: keys and reports stay readable and stable between reruns."""
    if x == 0 or not math.isfinite(x):
        return x
    return round(x, digits - 1 - int(math.floor(math.log10(abs(x)))))


def eq16_shape(kk: float, coefs: dict) -> float | None:
    """e_U + f_U/(kk + g_U) of eq. 16 (E = 2 E_c RR * shape), None without the coefficients."""
    try:
        return eq.eq16_shape(kk, coefs["e_U"], coefs["f_U"], coefs["g_U"])
    except KeyError:
        return None


h_u_from_nu = eq.eq19_h_u  # eq. 19 solved for h_U at a simulated (kk, nu)


TARGETS = ("sigma_t", "fc", "both")  # what sets sigma_cn: the paper's eq. 11 (sigma_t), fc, or both
STRENGTH_STEP = (1 / 3, 3.0)  # one adjustment scales sigma_cn by at most 3x either way (trust region)
E_STEP = (0.5, 2.0)  # E is linear in E_c: a larger factor means a bad measurement, not a far-off E_c
SLOPE = (0.25, 2.0)  # a measured d ln(strength)/d ln(sigma_cn) outside this is noise: use eq. 11's 1


def _clamp(f: float, lo_hi: tuple[float, float]) -> float:
    return min(max(f, lo_hi[0]), lo_hi[1])


def slope(history: list[dict], base: dict, quantity: str) -> tuple[float, str | None]:
    """d ln(quantity)/d ln(sigma_cn) from ``base`` and the latest other set of ``history`` (same strength
    ratio and kk): the secant that replaces eq. 11's exponent 1 once two sets were simulated."""
    m0, y0 = base["micro"], base["simulated"].get(quantity)
    for h in reversed(history):
        m1, y1 = h["micro"], h["simulated"].get(quantity)
        if h["name"] == base["name"] or not (y0 and y1):
            continue
        if not (math.isclose(strength_ratio(m1), strength_ratio(m0), rel_tol=1e-6)
                and math.isclose(m1["kk"], m0["kk"], rel_tol=1e-6)):
            continue
        dx = math.log(m0["sigma_cn"] / m1["sigma_cn"])
        if abs(dx) < 0.01:
            continue
        p = math.log(y0 / y1) / dx
        if SLOPE[0] <= p <= SLOPE[1]:
            return p, h["name"]
        return 1.0, f"{h['name']} (slope {p:.3g} out of range, eq. 11's 1 used)"
    return 1.0, None


def propose(base: dict, lab: dict, *, adjust_kk: bool = False, eq16: dict | None = None,
            ratio: float | None = None, target: str = "sigma_t",
            history: list[dict] | None = None) -> tuple[dict, dict]:
    """The next micro-parameter set from a simulated one, and its derivation (factors, formulas).

    ``base``: ``{"name", "micro", "simulated"}`` with simulated sigma_t (fc for target fc) and E.
    ``ratio``: the strength ratio to keep (default the base's own).  ``history``: sets simulated before;
    with one of the same ratio, the strength's measured exponent in sigma_cn replaces eq. 11's 1 (secant).
    ``target``: sigma_t (the paper: eq. 11), fc (eqs. 12/13: fc proportional to sigma_cn at a fixed
    ratio) or both (the geometric mean of the two factors: equal and opposite errors).
    Raises ValueError when what the target needs, or E, was not simulated.
    """
    if target not in TARGETS:
        raise ValueError(f"unknown strength target {target!r}; choose one of {', '.join(TARGETS)}")
    sim, m = base["simulated"], dict(base["micro"])
    needs = {"sigma_t": ("sigma_t",), "fc": ("fc",), "both": ("sigma_t", "fc")}[target] + ("E",)
    missing = [q for q in needs if not sim.get(q)]
    if missing:
        raise ValueError(f"set {base['name']}: {', '.join(missing)} must be simulated to adjust from it")
    ratio = strength_ratio(m) if ratio is None else ratio
    history = history or []
    steps, factors = [], {}
    for q, why in (("sigma_t", "eq. 11: sigma_t proportional to sigma_cn"),
                   ("fc", "eqs. 12/13: fc proportional to sigma_cn at a fixed tau_cs/sigma_cn")):
        if q not in needs:
            continue
        p, against = slope(history, base, q)
        f = (lab[q] / sim[q]) ** (1.0 / p)
        factors[q] = {"ratio": lab[q] / sim[q], "exponent": p, "against": against, "factor": f}
        how = (f"({lab[q] / 1e6:.3f}/{sim[q] / 1e6:.3f})" + (f"^(1/{p:.3g})" if p != 1.0 else "")
               + f" = {f:.4f}")
        steps.append(f"{q}: factor {how} ({why}" + (f"; exponent measured against {against}" if against else "")
                     + ")")
    f_s = math.exp(sum(math.log(v["factor"]) for v in factors.values()) / len(factors))
    f_s_used = _clamp(f_s, STRENGTH_STEP)
    f_e = lab["E"] / sim["E"]
    f_e_used = _clamp(f_e, E_STEP)
    new = dict(m)
    new["sigma_cn"] = _round(m["sigma_cn"] * f_s_used)
    new["tau_cs"] = _round(ratio * new["sigma_cn"])
    new["E_c"] = _round(m["E_c"] * f_e_used)
    steps.append(f"sigma_cn = {m['sigma_cn'] / 1e6:.3f} MPa x {f_s_used:.4f}"
                 + (" (geometric mean of the two)" if len(factors) > 1 else "")
                 + (f" (clamped from {f_s:.4f})" if f_s_used != f_s else "")
                 + f" = {new['sigma_cn'] / 1e6:.3f} MPa")
    steps.append(f"tau_cs = {ratio:g} x sigma_cn = {new['tau_cs'] / 1e6:.3f} MPa (strength ratio kept)")
    steps.append(f"E_c = {m['E_c'] / 1e9:.3f} GPa x E_lab/E_sim ({lab['E'] / 1e9:.3f}/{sim['E'] / 1e9:.3f} = "
                 f"{f_e:.4f}" + (f", clamped to {f_e_used:.4f}" if f_e_used != f_e else "")
                 + f") = {new['E_c'] / 1e9:.3f} GPa (eq. 16: E proportional to E_c)")
    derivation = {"from": base["name"], "target": target, "strength_ratio": ratio, "strength_factors": factors,
                  "sigma_cn_factor": f_s_used, "E_factor": f_e_used,
                  "clamped": {"sigma_cn": f_s_used != f_s, "E_c": f_e_used != f_e}}
    if adjust_kk and sim.get("nu") and lab.get("nu") is not None and m["kk"] > 1:
        h_eff = h_u_from_nu(sim["nu"], m["kk"])
        kk_new = _round(kk_from_nu(lab["nu"], h_eff))
        shape_old, shape_new = eq16_shape(m["kk"], eq16 or {}), eq16_shape(kk_new, eq16 or {})
        comp = shape_old / shape_new if shape_old and shape_new else 1.0
        new["kk"] = kk_new
        new["E_c"] = _round(m["E_c"] * f_e_used * comp)
        steps.append(f"kk = (1 + nu_lab)/(1 - h_U nu_lab) = {kk_new:.4g} with h_U = {h_eff:.4g} re-estimated "
                     f"from the simulated nu {sim['nu']:.4g} at kk {m['kk']:.4g} (eq. 19)")
        if comp != 1.0:
            steps.append(f"E_c x {comp:.4f} for eq. 16's kk-dependence (e_U + f_U/(kk + g_U)) "
                         f"= {new['E_c'] / 1e9:.3f} GPa")
        derivation.update({"h_U_effective": h_eff, "kk_factor_E_c": comp})
    derivation["steps"] = steps
    return new, derivation


def same_set(a: dict, b: dict, rel: float = STALL) -> bool:
    """True when two micro sets differ by less than ``rel`` in every calibrated parameter."""
    return all(math.isclose(a[k], b[k], rel_tol=rel) for k in ("sigma_cn", "tau_cs", "E_c", "kk"))
