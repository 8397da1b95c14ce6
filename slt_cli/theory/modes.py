"""Table 2: the unit's five failure criteria, failure modes and macro strengths.

Bond areas (eq. 3, A = 2·min(R1, R2)·t, t = 1): the four large-small contacts C1-C4 have A = 2 Rmin,
the large-large contact C5 has A = 2 Rmax.  So a C1-C4 failure gives a strength ∝ RR and a C5 failure one
∝ (1 - RR), which is how table 2 reads.  Each row's criterion is the τcs/σcn at which its two
strengths are equal; below it the shear mode governs, above it the tension mode.

Readings that differ from the extracted text (docs/paper-errata.md): row 3's shear strength is
τcs RR(2 + cot²θ(kk+1)) (= τcs RR m/sin²θ; the text shows cos²θ), and row 5's criterion is
(2Rmin/Rmax)·cosθ/((1+sin²θ)kk) (the text shows the reciprocal of the θ-kk factor).
"""

from __future__ import annotations

import math

import numpy as np

from . import solver
from .unit import check_inputs, m_of, n_of, rr_of

ROWS = (
    # row, strength symbol, load case, shear-mode name, tension-mode name
    (1, "sigma_tx", "tension_x", "tension-induced shear", "tension-induced tension"),
    (2, "sigma_ty", "tension_y", "tension-induced shear", "tension-induced tension"),
    (3, "f_cx", "compression_x", "compression-induced shear", "compression-induced tension"),
    (4, "f_cy", "compression_y", "compression-induced shear", None),
    (5, "tau_max", "shear", "shear-induced shear", "shear-induced tension"),
)


def table2_strengths(theta_deg: float, kk: float, ratio: float) -> dict:
    """Per row: (shear-mode strength / τcs, tension-mode strength / σcn, criterion τcs/σcn), table 2.

    A row without a tension mode (row 4; row 3 when kk <= 1, C5 then stays in compression) has
    tension strength and criterion ``inf``.
    """
    t = math.radians(theta_deg)
    s, c = math.sin(t), math.cos(t)
    m, n, rr = m_of(theta_deg, kk), n_of(theta_deg, kk), rr_of(ratio)
    rows = {
        1: (rr * m / s ** 2, rr * (2 * c / s + 4 * (s / c) / (kk + 1))),
        2: (rr * 2 * m / c ** 2, (1 - rr) * (1 / c + 1 / (c ** 3 * (kk + (s / c) ** 2)))),
        3: (rr * (2 + (c / s) ** 2 * (kk + 1)),
            (1 - rr) * (c / s ** 2 + 2 / (c * s ** 2 * (kk - 1))) if kk > 1 else math.inf),
        4: (rr * (4 * (s / c) ** 2 + 2 * (kk + 1)), math.inf),
        5: ((1 - rr) * n / c, 2 * rr * n / (n - c * c)),
    }
    printed_criteria = {
        1: 2 * (s / c) / (kk + 1),
        2: ratio / 2 * c / (m - 1),
        3: ratio / (c * (kk - 1)) if kk > 1 else math.inf,
        4: math.inf,
        5: 2 / ratio * c / ((1 + s * s) * kk),
    }
    return {row: {"shear": sh, "tension": te, "criterion": printed_criteria[row]}
            for row, (sh, te) in rows.items()}


def failure_modes(theta_deg: float, kk: float, ratio: float, strength_ratio: float) -> list[dict]:
    """Table 2 at one point: for each row the mode name and the macro strength over its governing bond
    strength (``strength_over_bond``: over τcs in a shear mode, over σcn in a tension mode).

    ``strength_ratio`` is τcs/σcn.  ``strength_over_sigma_cn`` gives every row on one scale.
    """
    check_inputs(theta_deg, kk, ratio, strength_ratio)
    table = table2_strengths(theta_deg, kk, ratio)
    out = []
    for row, symbol, case, shear_name, tension_name in ROWS:
        r = table[row]
        shear_wins = strength_ratio < r["criterion"]
        if shear_wins:
            mode, bond, over = shear_name, "tau_cs", r["shear"]
            over_scn = r["shear"] * strength_ratio
        else:
            mode, bond, over = tension_name, "sigma_cn", r["tension"]
            over_scn = r["tension"]
        out.append({"row": row, "strength": symbol, "load_case": case,
                    "criterion": r["criterion"] if math.isfinite(r["criterion"]) else None,
                    "mode": mode, "governing_bond": bond, "strength_over_bond": over,
                    "strength_over_sigma_cn": over_scn})
    return out


def unit_strength(case: str, theta_deg: float, kk: float, ratio: float, strength_ratio: float) -> dict:
    """The unit's strength for one load case from the solver: the load at which the first of the five
    bonds reaches its normal (tension only) or shear strength, bond areas 2Rmin (C1-C4), 2Rmax (C5).

    Returns the macro stress over σcn, the failing contact (1-5) and whether it fails in ``tension``
    or ``shear``.  Exact equalities (e.g. C1-C4 together) report the lowest contact number.
    """
    check_inputs(theta_deg, kk, ratio, strength_ratio)
    t = math.radians(theta_deg)
    rmin = 1.0
    rmax = ratio * rmin
    length = rmin + rmax
    res = solver.solve_unit(theta_deg, kn=1.0, kk=kk, case=case, force=1.0)
    area = np.array([2 * rmin] * 4 + [2 * rmax])
    sigma_cn, tau_cs = 1.0, strength_ratio
    # load F at which each bond reaches its strength; compressed (or unloaded) bonds never break
    tiny = 1e-12
    fn, fs = res["fn"], np.abs(res["fs"])
    f_tension = np.full(5, np.inf)
    f_shear = np.full(5, np.inf)
    f_tension[fn > tiny] = sigma_cn * area[fn > tiny] / fn[fn > tiny]
    f_shear[fs > tiny] = tau_cs * area[fs > tiny] / fs[fs > tiny]
    # the macro stress divides the load by the unit's face that carries it
    face = {"tension_y": 2 * length * math.cos(t), "compression_y": 2 * length * math.cos(t),
            "tension_x": 2 * length * math.sin(t), "compression_x": 2 * length * math.sin(t),
            "shear": 2 * length * math.cos(t)}[case]
    i_t, i_s = int(np.argmin(f_tension)), int(np.argmin(f_shear))
    if f_tension[i_t] <= f_shear[i_s] * (1 + 1e-12):
        load, contact, kind = f_tension[i_t], i_t + 1, "tension"
    else:
        load, contact, kind = f_shear[i_s], i_s + 1, "shear"
    return {"strength_over_sigma_cn": float(load / face), "contact": contact, "kind": kind}
