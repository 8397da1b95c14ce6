"""The synthetic macro model of the tests: the paper's equation forms (slt_cli.equations) with known
coefficients, so a fit of its results must give them back.

One model, two coefficient sets:
- ``FAKE`` (fixed ``COEFFS``): what the fake YADE reports; fc and c are the smaller of their two
  branches (eqs. 12/13, 25).  The module-level functions are its.
- ``SYNTHETIC`` (``coefficients(rmin_mm, ratio)``, smooth in the geometry): the synthetic plan results
  of tests/fake_yade/synthetic.py.  fc and c switch branch at the strength ratio ``SWITCH`` (shear at
  tau_cs/sigma_cn <= SWITCH), so every strength-ratio bin of tables 7 and 12 lies in one branch.

Standard library and slt_cli.equations only at import (the fake interpreter imports this file by path; the
repository root is put first on sys.path so the checkout's own slt_cli is the one used).
Micro-parameters in SI, as in a spec's ``micro`` dict; outputs named as parse.macro_properties names them.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from slt_cli import equations as eq  # noqa: E402

COEFFS = {
    "a_D": 2.0, "b_D": 1.5,                                  # tension, eq. 9
    "K_B": 1.9,                                              # Brazilian, eq. 11
    "a_U": 1.635, "b_U": 1.448, "c_U": 3.095, "d_U": 0.257,  # UCS, eqs. 12 and 13
    "e_U": 0.422, "f_U": 2.453, "g_U": 2.274, "h_U": 1.927,  # E, eq. 16; nu, eq. 19
    "a_n": 1.3, "a_s": 5.0,                                  # cohesion, eq. 25
    "b_s": 0.13, "c_s": -1.0, "d_s": 0.22,                   # friction, eq. 26
}
SWITCH = 1.2  # tau_cs/sigma_cn at which SYNTHETIC's fc and c switch from the shear to the tensile branch
KK_POLE_FLOOR = 1.05  # SYNTHETIC's eq. 12 below kk = 1.05 (its pole at 1); fits use kk > 1 only


def coefficients(rmin_mm: float, ratio: float) -> dict:
    """SYNTHETIC's true coefficients at one geometry (paper-like magnitudes, smooth in Rmin and ratio)."""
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
    c["K_D"] = eq.eq9_k(3.5, c["a_D"], c["b_D"])        # eq. 9 at kk 3.5 (plan A)
    c["K_B"] = 0.5 * c["K_D"]                          # "K_D is about twice K_B" (section 2.3)
    c["K_E"] = 2.0 * eq.eq16_shape(3.5, c["e_U"], c["f_U"], c["g_U"])  # eq. 16 at kk 3.5 (plan F)
    return c


class Model:
    """Macro responses from one coefficient source; ``switch`` None: the smaller branch governs."""

    def __init__(self, coefs, switch: float | None):
        self.coefs, self.switch = coefs, switch

    def _c(self, micro, c):
        return c if c is not None else self.coefs(micro)

    def _shear_branch(self, micro) -> bool | None:
        if self.switch is None:
            return None
        return micro["tau_cs"] / micro["sigma_cn"] <= self.switch + 1e-12

    def tension(self, micro, form="eq9", c=None):
        c, RR, kk = self._c(micro, c), eq.rr(micro["ratio"]), micro["kk"]
        if form == "eq10":
            return eq.eq10(micro["sigma_cn"], RR, kk, c["c_D"], c["d_D"])
        return eq.eq9(micro["sigma_cn"], RR, kk, c["a_D"], c["b_D"])

    def brazilian(self, micro, c=None):
        return eq.eq11(micro["sigma_cn"], eq.rr(micro["ratio"]), self._c(micro, c)["K_B"])

    def ucs(self, micro, c=None):
        c, RR, kk = self._c(micro, c), eq.rr(micro["ratio"]), micro["kk"]
        shear = eq.eq13(micro["tau_cs"], RR, kk, c["c_U"], c["d_U"])
        branch = self._shear_branch(micro)
        if branch is None:  # eq. 12's pole at kk = 1: that branch never governs there
            tensile = math.inf if kk <= 1.0 else eq.eq12(micro["sigma_cn"], RR, kk, c["a_U"], c["b_U"])
            return min(tensile, shear)
        return shear if branch else eq.eq12(micro["sigma_cn"], RR, max(kk, KK_POLE_FLOOR), c["a_U"], c["b_U"])

    def young(self, micro, c=None):
        c = self._c(micro, c)
        return eq.eq16(micro["E_c"], eq.rr(micro["ratio"]), micro["kk"], c["e_U"], c["f_U"], c["g_U"])

    def poisson(self, micro, c=None):
        return eq.eq19(micro["kk"], self._c(micro, c)["h_U"])

    def cohesion(self, micro, c=None):
        c = self._c(micro, c)
        tensile = eq.eq25_tensile(micro["sigma_cn"], micro["ratio"], c["a_n"])
        shear = eq.eq25_shear(micro["tau_cs"], eq.rr(micro["ratio"]), c["a_s"])
        branch = self._shear_branch(micro)
        return min(tensile, shear) if branch is None else (shear if branch else tensile)

    def friction(self, micro, c=None):
        """tan(phi), eq. 26 (no kk dependence: plan I finds little)."""
        c = self._c(micro, c)
        return eq.eq26(micro["mu"], c["b_s"], c["c_s"], c["d_s"])

    def shear_strength(self, micro, normal_stress, c=None):
        return self.cohesion(micro, c) + normal_stress * self.friction(micro, c)

    def biaxial_sigma1(self, micro, confining, c=None):
        """Mohr-Coulomb peak with fc from eqs. 12/13 and phi from eq. 26."""
        phi = math.atan(self.friction(micro, c))
        return self.ucs(micro, c) + confining * math.tan(math.pi / 4 + phi / 2) ** 2

    def macro(self, spec: dict, c=None, noise: float = 0.0, tension_form: str = "eq9") -> dict:
        """Macro properties (SI) of a test spec; ``noise`` > 0: each strength and modulus gets its own
        reproducible relative perturbation, drawn from the spec itself."""
        kind, m, loading = spec["kind"], spec["micro"], spec.get("loading", {})
        if kind == "tension":
            out = {"sigma_t": self.tension(m, tension_form, c), "E": self.young(m, c)}
        elif kind == "brazilian":
            out = {"sigma_t": self.brazilian(m, c), "E": self.young(m, c)}
        elif kind == "ucs":
            out = {"fc": self.ucs(m, c), "E": self.young(m, c), "nu": self.poisson(m, c)}
        elif kind == "shear":
            sn = loading.get("normal_stress", 0.0)
            out = {"tau_peak": self.shear_strength(m, sn, c), "normal_stress": sn}
        elif kind == "biaxial":
            s3 = loading.get("confining", 0.0)
            s1 = self.biaxial_sigma1(m, s3, c)
            return {"sigma1_peak": s1, "peak_deviator": s1 - s3, "confining": s3, "E": self.young(m, c)}
        else:
            raise ValueError(f"synthetic model: no formula for kind {kind!r}")
        return {k: v * (1.0 if k == "normal_stress" else _noise(spec, noise, k)) for k, v in out.items()}


def _noise(spec: dict, noise: float, salt: str) -> float:
    """A reproducible relative perturbation (1 + noise * N(0, 1)) drawn from the spec itself."""
    if noise <= 0:
        return 1.0
    text = json.dumps({k: spec[k] for k in ("kind", "micro", "loading", "seed") if k in spec},
                      sort_keys=True) + salt
    seed = int(hashlib.sha256(text.encode()).hexdigest()[:12], 16)
    import numpy as np  # only the synthetic plan results are noisy; the fake YADE never asks
    return 1.0 + noise * float(np.random.default_rng(seed).standard_normal())


FAKE = Model(lambda micro: COEFFS, switch=None)
SYNTHETIC = Model(lambda micro: coefficients(micro["rmin"] * 1e3, micro["ratio"]), switch=SWITCH)

# The fake YADE's responses, as module functions (c: another coefficient dict).
tension_strength = FAKE.tension
brazilian_strength = FAKE.brazilian
ucs_strength = FAKE.ucs
young = FAKE.young
poisson = FAKE.poisson
cohesion = FAKE.cohesion
friction = FAKE.friction
shear_strength = FAKE.shear_strength
biaxial_sigma1 = FAKE.biaxial_sigma1
macro = FAKE.macro
