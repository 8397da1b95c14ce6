"""Synthetic plan results with known coefficients: what `slt fit` must give back.

The macro response of a spec follows the paper's equation forms (eqs. 9-13, 16, 19, 25, 26) with
coefficients that depend smoothly on the geometry (``coefficients(rmin_mm, ratio)``), so a fit per
geometry has a known answer at every cell.  The UCS and the cohesion switch failure mode at a fixed
strength ratio ``SWITCH`` (shear branch at tau_cs/sigma_cn <= SWITCH, tensile branch above), so every
strength-ratio bin of tables 7 and 12 and every plan-D strength ratio lies in one branch and its
coefficients are known exactly (``bin_truth``).  Real specimens switch with kk as well (table 2,
criterion 3); that is the engine's business, not this module's.

Standard library and numpy only at import (pandas only in ``results_frame``), so a fake YADE can use it.
Inputs are specs (SI, as ``scenes.test_spec`` makes them); outputs are SI, named as
``engine.parse.macro_properties`` names them.
"""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np

SWITCH = 1.2  # tau_cs/sigma_cn at which fc and c switch from the shear to the tensile branch


def coefficients(rmin_mm: float, ratio: float) -> dict:
    """The true coefficients at one geometry (paper-like magnitudes, smooth in Rmin and Rmax/Rmin)."""
    s = 1.0 + 0.2 * (rmin_mm - 0.2)  # a mild Rmin dependence, so each geometry has its own values
    c = {
        "a_D": 1.0 + 0.25 * ratio, "b_D": 0.5 + 0.15 * ratio,          # eq. 9
        "c_D": 0.8 - 0.04 * ratio, "d_D": 1.2 - 0.12 * ratio,          # eq. 10 (form "eq10")
        "a_U": 1.2 + 0.1 * ratio, "b_U": 1.0 + 0.3 * ratio,            # eq. 12
        "c_U": 2.0 + 0.6 * ratio, "d_U": 0.2 + 0.03 * ratio,           # eq. 13
        "e_U": 0.2 + 0.1 * ratio, "f_U": 2.0 + 0.4 * ratio, "g_U": 2.0 + 0.1 * ratio,  # eq. 16
        "h_U": 2.0 - 0.05 * ratio,                                     # eq. 19
        "a_n": 1.2 + 0.05 * ratio, "a_s": 1.1 + 0.1 * ratio,           # eq. 25
        "b_s": 0.6 + 0.04 * ratio, "c_s": 0.8, "d_s": 2.0,             # eq. 26
    }
    c = {k: v * s for k, v in c.items()}
    c["K_D"] = c["a_D"] + c["b_D"] / (3.5 + 1.0)       # eq. 9 at kk 3.5 (plan A)
    c["K_B"] = 0.5 * c["K_D"]                          # "K_D is about twice K_B" (section 2.3)
    c["K_E"] = 2.0 * (c["e_U"] + c["f_U"] / (3.5 + c["g_U"]))  # eq. 16 at kk 3.5 (plan F)
    return c


def _geo(micro: dict) -> tuple[float, float, float]:
    ratio = micro["ratio"]
    return micro["rmin"] * 1e3, ratio, 1.0 / (1.0 + ratio)


def tension(micro: dict, form: str = "eq9") -> float:
    rmin_mm, ratio, RR = _geo(micro)
    c, kk = coefficients(rmin_mm, ratio), micro["kk"]
    if form == "eq10":
        return micro["sigma_cn"] * (1 - RR) * (c["c_D"] + c["c_D"] ** 3 / (kk + c["d_D"]))
    return micro["sigma_cn"] * RR * (c["a_D"] + c["b_D"] / (kk + 1.0))


def brazilian(micro: dict) -> float:
    rmin_mm, ratio, RR = _geo(micro)
    return micro["sigma_cn"] * RR * coefficients(rmin_mm, ratio)["K_B"]


def ucs(micro: dict) -> float:
    rmin_mm, ratio, RR = _geo(micro)
    c, kk = coefficients(rmin_mm, ratio), micro["kk"]
    if micro["tau_cs"] / micro["sigma_cn"] <= SWITCH + 1e-12:
        return micro["tau_cs"] * RR * (c["c_U"] + c["d_U"] * (kk + 1.0))
    return micro["sigma_cn"] * (1 - RR) * (c["a_U"] + c["b_U"] / max(kk - 1.0, 0.05))


def young(micro: dict) -> float:
    rmin_mm, ratio, RR = _geo(micro)
    c = coefficients(rmin_mm, ratio)
    return 2.0 * micro["E_c"] * RR * (c["e_U"] + c["f_U"] / (micro["kk"] + c["g_U"]))


def poisson(micro: dict) -> float:
    rmin_mm, ratio, _ = _geo(micro)
    kk = micro["kk"]
    return (kk - 1.0) / (coefficients(rmin_mm, ratio)["h_U"] * kk + 1.0)


def cohesion(micro: dict) -> float:
    rmin_mm, ratio, RR = _geo(micro)
    c = coefficients(rmin_mm, ratio)
    if micro["tau_cs"] / micro["sigma_cn"] <= SWITCH + 1e-12:
        return micro["tau_cs"] * RR * c["a_s"]
    return micro["sigma_cn"] / ratio * c["a_n"]


def friction(micro: dict) -> float:
    """tan(phi), eq. 26 (no kk dependence: plan I finds little)."""
    rmin_mm, ratio, _ = _geo(micro)
    c = coefficients(rmin_mm, ratio)
    return c["b_s"] * (1.0 - c["c_s"] / (micro["mu"] + c["d_s"]))


def bin_truth(table: str, lo: float, hi: float, rmin_mm: float = 0.2, ratio: float = 1.67) -> dict:
    """The exact (a, b) of table 7 (fc = a sigma_cn + b tau_cs) or 12 (c = a sigma_cn + b tau_cs)
    in a strength-ratio bin at the plan-C/G geometry; a one-point bin [1, 1] gives only a + b."""
    RR = 1.0 / (1.0 + ratio)
    c = coefficients(rmin_mm, ratio)
    if table == "table07":
        shear_b, tensile_a = RR * (c["c_U"] + c["d_U"] * 4.5), (1 - RR) * (c["a_U"] + c["b_U"] / 2.5)
    else:
        shear_b, tensile_a = RR * c["a_s"], c["a_n"] / ratio
    if hi <= SWITCH:
        return {"a": 0.0, "b": shear_b, "a_plus_b": shear_b}
    if lo > SWITCH:
        return {"a": tensile_a, "b": 0.0, "a_plus_b": tensile_a}
    raise ValueError(f"bin {lo}-{hi} straddles the synthetic switch at {SWITCH}")


def _noise(spec: dict, noise: float, salt: str) -> float:
    """A reproducible relative perturbation (1 + noise * N(0, 1)) drawn from the spec itself."""
    if noise <= 0:
        return 1.0
    text = json.dumps({k: spec[k] for k in ("kind", "micro", "loading", "seed") if k in spec},
                      sort_keys=True) + salt
    seed = int(hashlib.sha256(text.encode()).hexdigest()[:12], 16)
    return 1.0 + noise * float(np.random.default_rng(seed).standard_normal())


def macro(spec: dict, noise: float = 0.0, tension_form: str = "eq9") -> dict:
    """Macro properties (SI) of a test spec, each with its own reproducible noise."""
    kind, m = spec["kind"], spec["micro"]
    loading = spec.get("loading", {})
    n = lambda name: _noise(spec, noise, name)  # noqa: E731
    if kind == "tension":
        return {"sigma_t": tension(m, tension_form) * n("sigma_t"), "E": young(m) * n("E")}
    if kind == "brazilian":
        return {"sigma_t": brazilian(m) * n("sigma_t")}
    if kind == "ucs":
        return {"fc": ucs(m) * n("fc"), "E": young(m) * n("E"), "nu": poisson(m) * n("nu")}
    if kind == "shear":
        sn = loading.get("normal_stress", 0.0)
        return {"tau_peak": (cohesion(m) + sn * friction(m)) * n("tau_peak"), "normal_stress": sn}
    if kind == "biaxial":
        s3 = loading.get("confining", 0.0)
        phi = math.atan(friction(m))
        s1 = ucs(m) + s3 * math.tan(math.pi / 4 + phi / 2) ** 2
        return {"sigma1_peak": s1, "peak_deviator": s1 - s3, "confining": s3}
    raise ValueError(f"no synthetic response for kind {kind!r}")


def results_frame(plan_spec: str, noise: float = 0.01, profile: str = "fast", seed: int = 1,
                  tension_form: str = "eq9", fail_every: int = 0):
    """A results table shaped as ``results.consolidate`` writes it, for the runs SPEC names,
    filled from ``macro``.  ``fail_every = k`` marks every k-th run failed (no macro values)."""
    import pandas as pd

    from . import definitions, results

    rows = []
    for i, run in enumerate(definitions.expand(plan_spec, profile=profile, seed=seed)):
        if fail_every and i % fail_every == fail_every - 1:
            props = {"status": "failed", "reason": "synthetic failure"}
        else:
            props = {"status": "ok", "reason": "", "steps": 1000, "wall_time": 1.0,
                     "coordination": 4.2, "n_disks": 1000, **macro(run.spec, noise, tension_form)}
        rows.append(results.row(run, props, key=f"synthetic-{run.plan}-{run.index:03d}"))
    return pd.DataFrame(rows, columns=results.COLUMNS)
