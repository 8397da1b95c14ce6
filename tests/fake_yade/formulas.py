"""Known macro responses of the fake YADE: the paper's equation forms with fixed coefficients.

A fit of fake results must give back ``COEFFS``.  Standard library only, so the
fake interpreter and any test can import it.  Micro-parameters in SI, as in a spec's
``micro`` dict (rmin, ratio, sigma_cn, tau_cs, kk, E_c, mu, ...).
"""

from __future__ import annotations

import math

COEFFS = {
    # tension, eq. 9: sigma_t = sigma_cn * RR * (a_D + b_D / (kk + 1))
    "a_D": 2.0, "b_D": 1.5,
    # Brazilian, eq. 11: sigma_t = sigma_cn * RR * K_B
    "K_B": 1.9,
    # UCS, eq. 12 (tensile branch) and eq. 13 (shear branch); fc is the smaller
    "a_U": 1.635, "b_U": 1.448, "c_U": 3.095, "d_U": 0.257,
    # E, eq. 16: E = 2 E_c RR (e_U + f_U / (kk + g_U)); nu, eq. 19: (kk - 1) / (h_U kk + 1)
    "e_U": 0.422, "f_U": 2.453, "g_U": 2.274, "h_U": 1.927,
    # cohesion, eq. 25: c = min(sigma_cn / ratio * a_n, tau_cs * RR * a_s)
    "a_n": 1.3, "a_s": 5.0,
    # friction, eq. 26: tan(phi) = b_s (1 - c_s / (mu + d_s))
    "b_s": 0.13, "c_s": -1.0, "d_s": 0.22,
}


def rr(micro: dict) -> float:
    return 1.0 / (1.0 + micro["ratio"])


def tension_strength(micro: dict, c: dict = COEFFS) -> float:
    return micro["sigma_cn"] * rr(micro) * (c["a_D"] + c["b_D"] / (micro["kk"] + 1.0))


def brazilian_strength(micro: dict, c: dict = COEFFS) -> float:
    return micro["sigma_cn"] * rr(micro) * c["K_B"]


def ucs_tensile_branch(micro: dict, c: dict = COEFFS) -> float:
    kk = micro["kk"]
    if kk <= 1.0:  # eq. 12 has a pole at kk = 1: that branch never governs there
        return math.inf
    return micro["sigma_cn"] * (1.0 - rr(micro)) * (c["a_U"] + c["b_U"] / (kk - 1.0))


def ucs_shear_branch(micro: dict, c: dict = COEFFS) -> float:
    return micro["tau_cs"] * rr(micro) * (c["c_U"] + c["d_U"] * (micro["kk"] + 1.0))


def ucs_strength(micro: dict, c: dict = COEFFS) -> float:
    return min(ucs_tensile_branch(micro, c), ucs_shear_branch(micro, c))


def young(micro: dict, c: dict = COEFFS) -> float:
    return 2.0 * micro["E_c"] * rr(micro) * (c["e_U"] + c["f_U"] / (micro["kk"] + c["g_U"]))


def poisson(micro: dict, c: dict = COEFFS) -> float:
    kk = micro["kk"]
    return (kk - 1.0) / (c["h_U"] * kk + 1.0)


def cohesion(micro: dict, c: dict = COEFFS) -> float:
    return min(micro["sigma_cn"] / micro["ratio"] * c["a_n"], micro["tau_cs"] * rr(micro) * c["a_s"])


def friction(micro: dict, c: dict = COEFFS) -> float:
    """tan(phi), the macro friction coefficient."""
    return c["b_s"] * (1.0 - c["c_s"] / (micro["mu"] + c["d_s"]))


def shear_strength(micro: dict, normal_stress: float, c: dict = COEFFS) -> float:
    return cohesion(micro, c) + normal_stress * friction(micro, c)


def biaxial_sigma1(micro: dict, confining: float, c: dict = COEFFS) -> float:
    """Mohr-Coulomb peak with fc from eqs. 12/13 and phi from eq. 26."""
    phi = math.atan(friction(micro, c))
    n_phi = math.tan(math.pi / 4 + phi / 2) ** 2
    return ucs_strength(micro, c) + confining * n_phi


def macro(spec: dict, c: dict = COEFFS) -> dict:
    """The macro properties (SI) the fake reports for a test spec, as parse.macro_properties names them."""
    kind, micro, loading = spec["kind"], spec["micro"], spec.get("loading", {})
    if kind == "tension":
        return {"sigma_t": tension_strength(micro, c), "E": young(micro, c)}
    if kind == "brazilian":
        return {"sigma_t": brazilian_strength(micro, c), "E": young(micro, c)}
    if kind == "ucs":
        return {"fc": ucs_strength(micro, c), "E": young(micro, c), "nu": poisson(micro, c)}
    if kind == "shear":
        sn = loading.get("normal_stress", 0.0)
        return {"tau_peak": shear_strength(micro, sn, c), "normal_stress": sn}
    if kind == "biaxial":
        s3 = loading.get("confining", 0.0)
        s1 = biaxial_sigma1(micro, s3, c)
        return {"sigma1_peak": s1, "peak_deviator": s1 - s3, "confining": s3, "E": young(micro, c)}
    raise ValueError(f"fake YADE: no formula for kind {kind!r}")
