"""The calibration's levers (micro-parameters the solver moves) and its targets (lab properties to meet).

Each lever is tied to its target through an SLT relation, which seeds the solver's Jacobian of the log
errors ln(sim/lab) with respect to the levers (log units, except the bond range):

  E_c            <-> E          eq. 16, E proportional to E_c; kk enters through e_U + f_U/(kk + g_U)
  kk             <-> nu         eq. 19, nu = (kk - 1)/(h_U kk + 1); also moves E (eq. 16) and fc (eqs. 12/13)
  sigma_cn       <-> sigma_t    eq. 11 (sigma_t proportional to sigma_cn), fc (eqs. 12/13)
  strength_ratio <-> fc/sigma_t tau_cs/sigma_cn, free within STRENGTH_RATIO: table 7's fc = a sigma_cn + b tau_cs,
                               or the measured fc and sigma_t against it (reach.RatioRelation)
  mu             <-> triaxial   eq. 26 (tan phi of plan H) through N_phi = tan^2(45 + phi/2)
  bond_range     <-> fc/sigma_t gamma (beyond the paper): bond pairs with gap <= gamma (R1 + R2); seeded
                               from the measured probe (docs/cbm-on-yade.md), no SLT relation

Pure functions; SI units.  ``solver.py`` moves the levers, ``verify.py`` simulates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import equations as eq
from ..engine.kinds import KINDS
from ..equations import BOND_RANGE_MAX
from ..errors import InputError
from . import reach

# tau_cs/sigma_cn the solver may use: fc saturates above ~2, a larger ratio would not move it (decisions.md)
STRENGTH_RATIO = (0.5, 3.0)
# with a bond range fc/sigma_t still grows with the ratio up to 5, the map's largest (docs/strength-ratio.md)
STRENGTH_RATIO_GAMMA = (0.5, 5.0)
# d ln(property)/d gamma as probed at smoke (docs/decisions.md); nu and N_phi low, the secants refit them
GAMMA_SLOPES = {"sigma_t": 1.45, "fc": 2.23, "E": 1.15, "nu": -1.2, "n_phi": 2.0}
# A lab fc/sigma_t above FC_SIGMA_T_AT_GAMMA0 (the largest measured at gamma 0 over seeds and strength
# ratios) is out of reach at gamma 0: bond_range auto starts where the measured map (reach.py) reaches it.
FC_SIGMA_T_AT_GAMMA0 = 5.5
AUTO_GAMMA = 0.25  # where auto starts when no map is at hand (the map's smallest gamma past the plain CBM)
GAMMA_LEVER_MAX = 0.4  # the lever's upper bound without a map: the linear slopes hold over 0-0.4


def auto_bond_range(lab: dict, profile: str = "fast") -> float:
    """Where ``bond_range: auto`` starts: 0 while the lab's fc/sigma_t is within the plain CBM's reach, else
    the smallest gamma whose measured fc/sigma_t reaches it (reach.choose)."""
    if not lab.get("sigma_t") or not lab.get("fc"):
        return 0.0
    ratio = lab["fc"] / lab["sigma_t"]
    if ratio <= FC_SIGMA_T_AT_GAMMA0:
        return 0.0
    c = reach.choose(ratio, profile, FC_SIGMA_T_AT_GAMMA0)
    return c.gamma if c.gamma > 0 else AUTO_GAMMA


def gamma_max(profile: str) -> float:
    """The bond-range lever's upper bound: the longest gamma the measured map holds (else GAMMA_LEVER_MAX)."""
    return min(BOND_RANGE_MAX, max(GAMMA_LEVER_MAX, reach.largest_gamma(profile)))


@dataclass(frozen=True)
class Lever:
    name: str
    log: bool          # moved in ln units (positive quantities) or linearly (bond range)
    lo: float          # bounds, natural units (None-free: the start decides for wide ones)
    hi: float
    step: float        # largest move in one iteration, in the lever's units (ln or linear)
    tied_to: str       # what it mainly moves, for the report

    def to_x(self, v: float) -> float:
        return math.log(v) if self.log else float(v)

    def from_x(self, x: float) -> float:
        return math.exp(x) if self.log else float(x)


def levers(start: dict, *, triaxial: bool, kk_free: bool = True, bond_range: bool = False,
           gamma_hi: float = GAMMA_LEVER_MAX) -> list[Lever]:
    """The active levers for a start micro set: strength scale and ratio, E_c, kk, mu, bond range."""
    out = [
        Lever("sigma_cn", True, start["sigma_cn"] / 20, start["sigma_cn"] * 20, math.log(3), "sigma_t, fc (eqs. 11-13)"),
        Lever("strength_ratio", True, *(STRENGTH_RATIO_GAMMA if bond_range or start.get("bond_range", 0.0) > 0
                                        else STRENGTH_RATIO), math.log(2), "fc/sigma_t (table 7)"),
        Lever("E_c", True, start["E_c"] / 20, start["E_c"] * 20, math.log(2), "E (eq. 16)"),
    ]
    if kk_free:
        out.append(Lever("kk", True, 1.05, 8.0, math.log(1.5), "nu (eq. 19)"))
    if triaxial:
        out.append(Lever("mu", True, 0.1, 5.0, math.log(2), "triaxial peaks (eq. 26)"))
    if bond_range:
        out.append(Lever("bond_range", False, 0.0, min(BOND_RANGE_MAX, gamma_hi), 0.1,
                         "fc/sigma_t, triaxial (bond range)"))
    return out


def lever_value(micro: dict, name: str) -> float:
    if name == "strength_ratio":
        return micro["tau_cs"] / micro["sigma_cn"]
    return micro.get(name, 0.0) if name == "bond_range" else micro[name]


def to_x(micro: dict, active: list[Lever]) -> np.ndarray:
    return np.array([lv.to_x(lever_value(micro, lv.name)) for lv in active])


def to_micro(x: np.ndarray, active: list[Lever], base: dict) -> dict:
    """The micro set at lever values ``x`` (levers not active keep ``base``'s values), rounded."""
    m = dict(base)
    vals = {lv.name: lv.from_x(xi) for lv, xi in zip(active, x)}
    ratio = vals.get("strength_ratio", base["tau_cs"] / base["sigma_cn"])
    for name, v in vals.items():
        if name not in ("strength_ratio",):
            m[name] = v
    m["tau_cs"] = m["sigma_cn"] * ratio
    for k in ("sigma_cn", "tau_cs", "E_c", "kk", "mu"):
        m[k] = round_sig(m[k])
    if "bond_range" in m:
        m["bond_range"] = max(0.0, round(m["bond_range"], 4))  # the solver's bounds allow -1e-12
    return m


def round_sig(x: float, digits: int = 5) -> float:
    """Round to significant digits: keys and reports stay readable and stable between reruns."""
    if x == 0 or not math.isfinite(x):
        return x
    return round(x, digits - 1 - int(math.floor(math.log10(abs(x)))))


# --- targets --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Target:
    name: str            # sigma_t, fc, E, nu, triaxial@<sigma3 in MPa>MPa
    kind: str            # the priority class: sigma_t, fc, E, nu, triaxial
    lab: float           # SI
    confining: float = 0.0

    def error(self, simulated: float) -> float:
        return simulated / self.lab - 1.0

    def residual(self, simulated: float) -> float:
        """ln(sim/lab), floored so a zero nu (or c, phi) stays finite."""
        floor = {"nu": 1e-3, "phi": 1e-3, "c": 1e3}.get(self.kind, 1e-30)
        return math.log(max(simulated, floor) / max(self.lab, floor))


def triaxial_name(confining: float) -> str:
    return f"triaxial@{confining / 1e6:g}MPa"


def targets(lab: dict, names: tuple[str, ...]) -> list[Target]:
    """Target objects in priority order (``names`` as ``CalibrationInput.target_names`` gives them)."""
    out = []
    for kind in names:
        if kind == "triaxial":
            out += [Target(triaxial_name(t["confining"]), "triaxial", t["peak"], t["confining"])
                    for t in lab["triaxial"]]
        else:
            out.append(Target(kind, kind, lab[kind]))
    return out


def mohr_coulomb(peaks: dict) -> tuple[float, float] | None:
    """(c in Pa, phi in rad) through {sigma3: sigma1 peak} (``equations.mohr_coulomb_principal``, eq. 23);
    None when fewer than two peaks or the line gives no positive c and phi (N_phi <= 1 or intercept <= 0)."""
    if len(peaks) < 2:
        return None
    try:
        c, phi = eq.mohr_coulomb_principal(list(peaks), list(peaks.values()))
    except InputError:
        return None
    return (c, phi) if c > 0 and phi > 0 else None


def run_values(kind: str, confining: float, macro: dict) -> dict:
    """The target values one finished run gives (finite ones only): a biaxial its sigma1 peak under its
    ``triaxial_name``, another test what its kind gives a calibration (``Kind.takes``)."""
    names = {"sigma1_peak": triaxial_name(confining)} if kind == "biaxial" else {q: q for q in KINDS[kind].takes}
    return {name: float(macro[q]) for q, name in names.items()
            if macro.get(q) is not None and math.isfinite(macro[q])}


def add_mohr_coulomb(vals: dict, triaxial: list) -> None:
    """One seed's c and phi (eq. 23) into its values ``vals``, when it holds every lab peak of ``triaxial``."""
    peaks = {t["confining"]: vals[triaxial_name(t["confining"])] for t in triaxial
             if triaxial_name(t["confining"]) in vals}
    mc = mohr_coulomb(peaks) if len(peaks) == len(triaxial) else None
    if mc:
        vals["c"], vals["phi"] = mc


# --- the Jacobian seeded from the SLT relations -----------------------------------------------------

def fc_ratio_slope(r: float, tables=None) -> float:
    """d ln fc / d ln(tau_cs/sigma_cn) at a fixed sigma_cn: b r/(a + b r) of table 7's bin holding r.

    Between the bins: 1 in the shear regime (r < 0.9, fc proportional to tau_cs), 0 in the tensile one
    (r > 1.3), linear in between.
    """
    if tables is not None:
        try:
            a = tables.lookup("a_fc", strength_ratio=r).value
            b = tables.lookup("b_fc", strength_ratio=r).value
            return max(0.0, min(1.0, b * r / (a + b * r)))
        except Exception:  # noqa: BLE001 - no bin at r: the fallback below
            pass
    return min(1.0, max(0.0, (1.3 - r) / 0.4))


def dlog(f, x: float, h: float = 1e-4) -> float:
    """d ln f / d ln x at x (central difference): the slopes of the equations module's forward forms."""
    up, down = f(x * math.exp(h)), f(x * math.exp(-h))
    return (math.log(up) - math.log(down)) / (2 * h) if up > 0 and down > 0 else 0.0


def _fc_kk_slope(micro: dict, c: dict, w_shear: float) -> float:
    """d ln fc/d ln kk: eq. 13 in the shear regime, eq. 12 in the tensile one, weighted by w_shear."""
    kk = micro["kk"]
    tensile = shear = 0.0
    if {"a_U", "b_U"} <= set(c) and kk > 1:
        tensile = dlog(lambda k: eq.eq12_k(k, c["a_U"], c["b_U"]), kk)
    if {"c_U", "d_U"} <= set(c):
        shear = dlog(lambda k: eq.eq13_k(k, c["c_U"], c["d_U"]), kk)
    return w_shear * shear + (1 - w_shear) * tensile


def _e_kk_slope(micro: dict, c: dict) -> float:
    if not {"e_U", "f_U", "g_U"} <= set(c):
        return 0.0
    return dlog(lambda k: eq.eq16_shape(k, c["e_U"], c["f_U"], c["g_U"]), micro["kk"])


def _nu_kk_slope(micro: dict, c: dict) -> float:
    kk = micro["kk"]
    return dlog(lambda k: eq.eq19(k, c.get("h_U", 1.9)), kk) if kk > 1 else 1.0


MU_SLOPE_FLOOR = 0.3  # |d ln N_phi/d ln mu| seeded at least this (see n_phi)
# d ln N_phi / d ln(tau_cs/sigma_cn): the peaks' slope in sigma3 rises with the ratio where fc no longer does
# (beyond the paper's eq. 26: mu alone), and mu barely moves it (triaxial_probe.py; docs/decisions.md)
N_PHI_RATIO_SLOPE = 0.5


def _n_of(tan_phi: float) -> float:
    """N_phi = tan^2(45 + phi/2) (eq. 23's slope of sigma1 in sigma3)."""
    return math.tan(math.pi / 4 + math.atan(tan_phi) / 2) ** 2


def n_phi(micro: dict, c: dict) -> tuple[float, float]:
    """(N_phi, d ln N_phi / d ln mu) from eq. 26, tan phi = b_s (1 - c_s/(mu + d_s)).

    Table 13's fits make mu nearly inert near 1.7 (docs/decisions.md): seeded as such, mu would never
    move and the secant updates never learn its real effect, so the slope is floored
    at MU_SLOPE_FLOOR with eq. 26's sign.
    """
    b, cs, d = c.get("b_s", 0.66), c.get("c_s", 0.11), c.get("d_s", 0.42)

    def n_at(mu):
        return _n_of(max(1e-3, eq.eq26(mu, b, cs, d)))

    slope = dlog(n_at, micro["mu"])
    return n_at(micro["mu"]), math.copysign(max(abs(slope), MU_SLOPE_FLOOR), slope if slope else 1.0)


def seed_jacobian(micro: dict, tgts: list[Target], active: list[Lever], coefs: dict,
                  tables=None, relation=None) -> np.ndarray:
    """d ln(property)/d lever at ``micro`` from eqs. 11-13, 16, 19, 26, table 7 and the bond-range probe.

    ``relation`` (reach.RatioRelation, the model's measured fc and sigma_t against the strength ratio at
    gamma 0): the strength ratio's entries of fc and sigma_t come from it instead of table 7 (with sigma_t
    0): on YADE the Brazilian follows tau_cs below a ratio of ~1.25 as the UCS does, so there fc/sigma_t
    barely moves with the ratio (docs/strength-ratio-jacobian.md)."""
    r = micro["tau_cs"] / micro["sigma_cn"]
    measured = relation.slopes(r) if relation is not None else None
    s_r = measured["fc"] if measured else fc_ratio_slope(r, tables)
    w_shear = min(1.0, max(0.0, s_r))
    n, dn = n_phi(micro, coefs)
    phi = 2 * (math.atan(math.sqrt(n)) - math.pi / 4)
    rows = {
        "sigma_t": {"sigma_cn": 1.0, "bond_range": GAMMA_SLOPES["sigma_t"],
                    **({"strength_ratio": measured["sigma_t"]} if measured else {})},
        "fc": {"sigma_cn": 1.0, "strength_ratio": s_r, "kk": _fc_kk_slope(micro, coefs, w_shear),
               "bond_range": GAMMA_SLOPES["fc"]},
        "E": {"E_c": 1.0, "kk": _e_kk_slope(micro, coefs), "bond_range": GAMMA_SLOPES["E"]},
        "nu": {"kk": _nu_kk_slope(micro, coefs), "bond_range": GAMMA_SLOPES["nu"]},
    }
    # Mohr-Coulomb from the biaxial peaks (eq. 23): c = b/(2 sqrt(N_phi)) moves like fc and falls with
    # N_phi; phi = 2 (atan(sqrt(N_phi)) - 45 deg), so d ln phi = sqrt(N_phi)/((1 + N_phi) phi) d ln N_phi
    k_phi = math.sqrt(n) / ((1 + n) * phi) if phi > 0 else 1.0
    g_n = GAMMA_SLOPES["n_phi"]
    g_r = N_PHI_RATIO_SLOPE
    rows["c"] = {**rows["fc"], "mu": -dn / 2, "bond_range": GAMMA_SLOPES["fc"] - g_n / 2,
                 "strength_ratio": s_r - g_r / 2}
    rows["phi"] = {"mu": k_phi * dn, "bond_range": k_phi * g_n, "strength_ratio": k_phi * g_r}
    J = np.zeros((len(tgts), len(active)))
    for i, t in enumerate(tgts):
        if t.kind == "triaxial":
            # sigma1 = fc + sigma3 N_phi: the fc share moves like fc, the confined share with N_phi (mu)
            share = max(0.3, 1.0 - t.confining * n / t.lab)
            row = {k: share * v for k, v in rows["fc"].items()}
            row["mu"] = (1.0 - share) * dn
            row["strength_ratio"] = share * s_r + (1.0 - share) * g_r
            row["bond_range"] = share * GAMMA_SLOPES["fc"] + (1.0 - share) * GAMMA_SLOPES["n_phi"]
        else:
            row = rows[t.kind]
        for j, lv in enumerate(active):
            J[i, j] = row.get(lv.name, 0.0)
    return J


# Which levers move which property at all (the secant updates fit only these entries; the others stay at
# the seed's 0).  E_c scales every contact stiffness: E, not nu (a ratio of strains) nor the strengths
# (eqs. 11-13 hold no E_c); sigma_cn, tau_cs/sigma_cn and mu are strengths and friction: not E, not nu.
# Noisy runs would otherwise teach the Jacobian couplings that do not exist (docs/decisions.md).
MOVES = {"sigma_cn": {"sigma_t", "fc", "triaxial", "c"},
         "strength_ratio": {"sigma_t", "fc", "triaxial", "c", "phi"},  # phi: N_PHI_RATIO_SLOPE
         "E_c": {"E"},
         "mu": {"fc", "triaxial", "c", "phi"}}


def moves(lever: str, kind: str) -> bool:
    """Whether ``lever`` can move a target of ``kind`` (kk and the bond range move every property)."""
    return kind in MOVES.get(lever, {kind})


# Plausible ranges of the main entries; a secant update from noisy runs is clipped to them.
J_LIMITS = {("sigma_t", "sigma_cn"): (0.3, 1.5), ("fc", "sigma_cn"): (0.1, 1.5), ("E", "E_c"): (0.5, 1.5),
            ("nu", "kk"): (0.1, 4.0)}
J_ABS = 4.0  # any other entry: |d ln y/d lever| <= 4


def clip_jacobian(J: np.ndarray, tgts: list[Target], active: list[Lever]) -> np.ndarray:
    J = np.clip(J, -J_ABS, J_ABS)
    for i, t in enumerate(tgts):
        for j, lv in enumerate(active):
            lim = J_LIMITS.get((t.kind, lv.name))
            if lim:
                J[i, j] = min(max(J[i, j], lim[0]), lim[1])
    return J
