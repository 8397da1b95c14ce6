"""Analytic calibration: section 4's steps (figure 16) read from the lookup tables, without simulation.

Step 1 radii (from the input), step 2 kk from Poisson's ratio (eq. 19, table 11), step 3 E_c from
Young's modulus (eq. 16, table 10), step 4 mu (input, default 1.7), step 5 bond strengths from the UCS
(eq. 12 at tau_cs/sigma_cn = 2 and eq. 13 at 1, table 8), plus sigma_cn from the Brazilian strength
(eq. 11, table 4 K_B).  Each number carries the coefficients and table cells it came from.

All quantities are SI.  The inversions are pure functions so they can be tested against the paper's
own arithmetic and reused by the simulation loop.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import equations as eq
from ..errors import InputError, TableError
from ..inputs import CalibrationInput
from ..lookup import Lookup, TableSet
from . import reach
from .levers import FC_SIGMA_T_AT_GAMMA0, auto_bond_range, round_sig

SR_TENSILE = 2.0  # tau_cs/sigma_cn of the eq. 12 branch (table 8's eq. 12 rows; paper's set 1)
SR_SHEAR = 1.0  # tau_cs/sigma_cn of the eq. 13 branch used in step 5 (paper's set 2)


# --- the paper's equations (slt_cli/equations.py), solved for the micro-parameter ----------------
rr = eq.rr
e_c_from_e = eq.eq16_e_c          # eq. 16 solved for E_c
tau_cs_eq13 = eq.eq13_tau_cs      # eq. 13 solved for tau_cs
sigma_cn_eq11 = eq.eq11_sigma_cn  # eq. 11 (Brazilian) solved for sigma_cn
sigma_t_eq11 = eq.eq11


def kk_from_nu(nu: float, h_u: float) -> float:
    """Eq. 19 solved for kk, with the lab's nu out of its reach as an input error."""
    if 1.0 - h_u * nu <= 0:
        raise InputError(
            f"lab.poisson_ratio: {nu:g} is out of reach of eq. 19 with h_U = {h_u:.3f} "
            f"(needs nu < 1/h_U = {1 / h_u:.3f})")
    return eq.eq19_kk(nu, h_u)


def sigma_cn_eq12(fc: float, RR: float, kk: float, a_u: float, b_u: float) -> float:
    """Eq. 12 solved for sigma_cn, with its pole at kk = 1 as an input error."""
    if kk <= 1:
        raise InputError(f"lab.poisson_ratio gives kk = {kk:.3f} <= 1, where eq. 12 is singular; "
                         "nu must be > 0")
    return eq.eq12_sigma_cn(fc, RR, kk, a_u, b_u)


# --- result ---------------------------------------------------------------------------------------

@dataclass
class Candidate:
    name: str
    label: str
    sigma_cn: float
    tau_cs: float
    strength_ratio: float
    equation: str
    predicted: dict = field(default_factory=dict)  # macro properties the tables predict for this set

    def as_dict(self) -> dict:
        return {"name": self.name, "label": self.label, "sigma_cn": self.sigma_cn, "tau_cs": self.tau_cs,
                "strength_ratio": self.strength_ratio, "equation": self.equation,
                "predicted": self.predicted}


@dataclass
class AnalyticResult:
    name: str
    tables: str
    rmin: float
    ratio: float
    RR: float
    kk: float
    E_c: float
    mu: float
    h_u: float
    candidates: list[Candidate]
    provenance: dict
    unavailable: dict = field(default_factory=dict)  # candidate name -> why it could not be computed
    notes: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)  # coefficients read beyond the tables (nearest cells)
    reach: list[str] = field(default_factory=list)  # what the lab's fc/sigma_t asks of the model (reach.py)
    start: dict = field(default_factory=dict)  # what the simulation starts from (simulation_start)

    def candidate(self, name: str) -> Candidate | None:
        return next((c for c in self.candidates if c.name == name), None)

    def as_dict(self) -> dict:
        return {
            "name": self.name, "mode": "analytic", "tables": self.tables,
            "rmin": self.rmin, "ratio": self.ratio, "RR": self.RR,
            "kk": self.kk, "E_c": self.E_c, "mu": self.mu, "h_U": self.h_u,
            "candidates": [c.as_dict() for c in self.candidates],
            "unavailable": self.unavailable,
            "provenance": self.provenance,
            "notes": self.notes,
            "warnings": self.warnings,
            "reach": self.reach,
            "start": self.start,
        }


def _coefs(lookups: dict[str, Lookup]) -> dict:
    return {k: v.as_dict() for k, v in lookups.items()}


# --- the steps ------------------------------------------------------------------------------------

def step2_kk(inp: CalibrationInput, tables: TableSet) -> tuple[float, float, dict]:
    """h_U at strength ratios 1 and 2 (table 11), their mean (the paper's choice while tau_cs/sigma_cn is
    open), then eq. 19."""
    p = inp.particles
    found: dict[str, Lookup] = {}
    missing: list[str] = []
    for sr in (SR_SHEAR, SR_TENSILE):
        try:
            found[f"h_U(sr={sr:g})"] = tables.lookup("h_U", p.rmin, p.ratio, sr)
        except TableError as err:
            missing.append(str(err))
    if not found:
        raise TableError(missing[0])
    h_u = sum(l.value for l in found.values()) / len(found)
    kk = kk_from_nu(inp.lab.poisson_ratio, h_u)
    prov = {
        "equation": "19", "formula": "kk = (1 + nu)/(1 - h_U nu), h_U = mean over strength ratios 1 and 2",
        "inputs": {"nu": inp.lab.poisson_ratio}, "h_U": h_u, "coefficients": _coefs(found),
    }
    if missing:
        prov["note"] = "h_U from one strength ratio only: " + "; ".join(missing)
    return kk, h_u, prov


def step3_e_c(inp: CalibrationInput, tables: TableSet, kk: float) -> tuple[float, dict]:
    p = inp.particles
    RR = rr(p.ratio)
    looks = {k: tables.lookup(k, p.rmin, p.ratio) for k in ("e_U", "f_U", "g_U")}
    E_c = e_c_from_e(inp.lab.youngs_modulus, RR, kk, *(looks[k].value for k in ("e_U", "f_U", "g_U")))
    prov = {"equation": "16", "formula": "E = 2 E_c RR (e_U + f_U/(kk + g_U))",
            "inputs": {"E": inp.lab.youngs_modulus, "RR": RR, "kk": kk}, "coefficients": _coefs(looks)}
    return E_c, prov


def _predict(tables: TableSet, inp: CalibrationInput, sigma_cn: float) -> tuple[dict, dict]:
    """The Brazilian strength eq. 11 predicts for a sigma_cn (empty if K_B is not in the tables)."""
    p = inp.particles
    try:
        kb = tables.lookup("K_B", p.rmin, p.ratio)
    except TableError:
        return {}, {}
    return {"sigma_t": sigma_t_eq11(sigma_cn, rr(p.ratio), kb.value)}, {"K_B": kb.as_dict()}


def step5_candidates(inp: CalibrationInput, tables: TableSet, kk: float):
    p, fc, RR = inp.particles, inp.lab.ucs, rr(inp.particles.ratio)
    candidates: list[Candidate] = []
    provenance: dict = {}
    unavailable: dict = {}

    def attempt(name, build):
        try:
            cand, prov = build()
        except TableError as err:
            unavailable[name] = str(err)
            return
        # eq. 11's prediction is only informative for sets not derived from eq. 11 itself
        pred, pred_prov = ({}, {}) if cand.equation == "11" else _predict(tables, inp, cand.sigma_cn)
        cand.predicted = pred
        if pred_prov:
            prov["predicted_with"] = {"equation": "11", "coefficients": pred_prov}
        candidates.append(cand)
        provenance[name] = prov

    def set1():
        looks = {k: tables.lookup(k, p.rmin, p.ratio, SR_TENSILE) for k in ("a_U", "b_U")}
        s = sigma_cn_eq12(fc, RR, kk, looks["a_U"].value, looks["b_U"].value)
        return (Candidate("set1", "eq. 12 (compression-induced tension), tau_cs/sigma_cn = 2",
                          s, SR_TENSILE * s, SR_TENSILE, "12"),
                {"equation": "12", "formula": "fc = sigma_cn (1 - RR)(a_U + b_U/(kk - 1)); tau_cs = 2 sigma_cn",
                 "inputs": {"fc": fc, "RR": RR, "kk": kk}, "coefficients": _coefs(looks)})

    def set2():
        looks = {k: tables.lookup(k, p.rmin, p.ratio, SR_SHEAR) for k in ("c_U", "d_U")}
        t = tau_cs_eq13(fc, RR, kk, looks["c_U"].value, looks["d_U"].value)
        return (Candidate("set2", "eq. 13 (compression-induced shear), tau_cs/sigma_cn = 1",
                          t / SR_SHEAR, t, SR_SHEAR, "13"),
                {"equation": "13", "formula": "fc = tau_cs RR (c_U + d_U (kk + 1)); sigma_cn = tau_cs",
                 "inputs": {"fc": fc, "RR": RR, "kk": kk}, "coefficients": _coefs(looks)})

    def brazilian():
        kb = tables.lookup("K_B", p.rmin, p.ratio)
        s = sigma_cn_eq11(inp.lab.brazilian_tensile_strength, RR, kb.value)
        return (Candidate("brazilian", "eq. 11 (Brazilian strength), tau_cs/sigma_cn = 2",
                          s, SR_TENSILE * s, SR_TENSILE, "11"),
                {"equation": "11", "formula": "sigma_t = sigma_cn RR K_B; tau_cs = 2 sigma_cn",
                 "inputs": {"sigma_t": inp.lab.brazilian_tensile_strength, "RR": RR},
                 "coefficients": {"K_B": kb.as_dict()}})

    attempt("set1", set1)
    attempt("set2", set2)
    attempt("brazilian", brazilian)
    if not candidates:
        raise TableError("no bond-strength candidate could be read from the tables: "
                         + "; ".join(f"{k}: {v}" for k, v in unavailable.items()))
    return candidates, provenance, unavailable


def table_warnings(provenance: dict) -> list[str]:
    """Every lookup warning (a coefficient read from the nearest cells beyond the table), once each."""
    found: list[str] = []

    def walk(node):
        if isinstance(node, dict):
            if isinstance(node.get("warning"), str) and node["warning"] not in found:
                found.append(node["warning"])
            for v in node.values():
                walk(v)

    walk(provenance)
    return found


def reach_warnings(inp: CalibrationInput) -> list[str]:
    """What the lab's fc/sigma_t asks of the model: a bond range, or more than the model reaches."""
    lab, o = inp.lab, inp.options
    ratio = lab.ucs / lab.brazilian_tensile_strength
    c = reach.choose(ratio, o.profile, FC_SIGMA_T_AT_GAMMA0)
    if not c.reachable and c.largest == c.largest:
        return [f"the lab's fc/sigma_t {ratio:.3g} is beyond what this model reaches: at most {c.largest:.3g} "
                f"(bond range {c.largest_gamma:g}, {c.profile} profile, seed mean; docs/strength-ratio.md); "
                "sigma_t will be given up unless it comes first in options.priority"]
    if c.gamma > 0 and o.bond_range == 0:
        return [f"the lab's fc/sigma_t {ratio:.3g} is beyond the {FC_SIGMA_T_AT_GAMMA0:g} the plain contact-bond "
                f"model reaches; bond_range auto would start at gamma {c.gamma:g} (fc/sigma_t {c.ratio:.3g})"]
    return []


def start_gamma(bond_range, lab: dict, profile: str) -> float:
    """The bond range the simulated candidates run at: the given one, or where auto starts (the measured map)."""
    return bond_range if bond_range != "auto" else auto_bond_range(lab, profile)


def simulation_start(result: AnalyticResult, gamma: float, profile: str, bias=None) -> list[tuple[str, dict]]:
    """The micro sets the simulation starts from: the analytic candidates, at a bond range gamma > 0 their
    strengths and E_c divided by the measured map's factors at gamma (reach.factors: the tables hold gamma 0
    only); ``bias`` (approach.Bias): a cheaper profile's sets aim at lab / bias."""
    f = dict(reach.factors(gamma, profile))
    if bias is not None:
        f = {k: v * bias.factor(k) for k, v in f.items()}
    out = []
    for c in result.candidates:
        strength = 1.0 / f["sigma_t" if c.equation == "11" else "fc"]
        micro = {"rmin": result.rmin, "ratio": result.ratio, "sigma_cn": c.sigma_cn * strength,
                 "tau_cs": c.tau_cs * strength, "kk": result.kk, "E_c": result.E_c / f["E"], "mu": result.mu}
        micro = {k: round_sig(v) for k, v in micro.items()}
        if gamma:
            micro["bond_range"] = gamma
        out.append((c.name, micro))
    return out


def _start_record(result: AnalyticResult, inp: CalibrationInput) -> dict:
    o = inp.options
    lab = {"fc": inp.lab.ucs, "sigma_t": inp.lab.brazilian_tensile_strength}
    gamma = start_gamma(o.bond_range, lab, o.profile)
    return {"profile": o.profile, "bond_range": gamma, "factors": dict(reach.factors(gamma, o.profile)),
            "sets": {name: micro for name, micro in simulation_start(result, gamma, o.profile)}}


def calibrate_analytic(inp: CalibrationInput, tables: TableSet) -> AnalyticResult:
    """Section 4 steps 1-5 for ``inp`` with coefficients from ``tables``."""
    p = inp.particles
    kk, h_u, prov_kk = step2_kk(inp, tables)
    E_c, prov_ec = step3_e_c(inp, tables, kk)
    candidates, prov_c, unavailable = step5_candidates(inp, tables, kk)
    provenance = {
        "rmin": {"source": "particles.rmin (section 4 step 1)"},
        "ratio": {"source": "particles.ratio (section 4 step 1)"},
        "kk": prov_kk, "E_c": prov_ec,
        "mu": {"source": "options.mu (section 4 step 4: the paper keeps 1.7 when the lab friction angle "
                         "cannot be used)"},
        **prov_c,
    }
    notes = [
        "Analytic mode: the numbers come from the lookup tables and eqs. 11-19 only; no simulation "
        "has checked them yet.",
        "set1 and set2 bracket the bond strengths (section 4); the simulation starts from them and moves "
        "every lever until the simulated lab tests meet the targets.",
    ]
    for name, why in unavailable.items():
        notes.append(f"{name}: not available ({why})")
    result = AnalyticResult(
        warnings=table_warnings(provenance), reach=reach_warnings(inp),
        name=inp.name, tables=tables.name, rmin=p.rmin, ratio=p.ratio, RR=rr(p.ratio), kk=kk, E_c=E_c,
        mu=inp.options.mu, h_u=h_u, candidates=candidates, provenance=provenance,
        unavailable=unavailable, notes=notes,
    )
    result.start = _start_record(result, inp)
    return result
