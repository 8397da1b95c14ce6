"""The registry of simulated lab tests: everything slt knows about a test kind, in one object.

A ``Kind`` holds the test's specimen shape (aspect, width per profile), the rough strength estimate
that sets its loading rate, its template, the parser of its macro properties, its results-table
columns, what a calibration set takes from it and its one-line summary.  Code that used to switch on
the kind asks ``KINDS[kind]`` instead, and a new test is one more entry here.

The runner's registry, which adds a spec's packing, template and context to these facts, is
``scenes.SCENES``: scenes reads the facts here, so this module imports nothing of the engine's above it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterator

import numpy as np

from .. import equations as eq
from ..errors import InputError
from .series import broken_bonds, elastic_window, need

PROFILES = ("smoke", "fast", "paper")

# Rough strengths from the paper's fits, used only to set rates, sampling and limits (never reported):
# tension K_D ~ 1.43 and Brazilian K_B ~ 0.8 (table 4), UCS the lower of the table-7 ends
# (1.55 sigma_cn, 1.76 tau_cs), shear c ~ 0.42 min(sigma_cn, tau_cs) (table 12) + 0.6 sigma_n.
K_D_ESTIMATE, K_B_ESTIMATE = 1.43, 0.8
FC_PER_SIGMA_CN, FC_PER_TAU_CS = 1.55, 1.76
C_ESTIMATE, FRICTION_ESTIMATE = 0.42, 0.6
BIAXIAL_SLOPE_ESTIMATE = 3.0  # d sigma1/d sigma3, a friction angle of ~30 degrees


# (micro, loading) -> estimated peak stress; named functions, so that a registry pickles (Dask)
def _fc_estimate(m: dict, ld: dict | None = None) -> float:
    return min(FC_PER_SIGMA_CN * m["sigma_cn"], FC_PER_TAU_CS * m["tau_cs"])


def _tension_estimate(m: dict, ld: dict) -> float:
    return m["sigma_cn"] * eq.rr(m["ratio"]) * K_D_ESTIMATE


def _brazilian_estimate(m: dict, ld: dict) -> float:
    return m["sigma_cn"] * eq.rr(m["ratio"]) * K_B_ESTIMATE


def _shear_estimate(m: dict, ld: dict) -> float:
    return C_ESTIMATE * min(m["sigma_cn"], m["tau_cs"]) + FRICTION_ESTIMATE * ld["normal_stress"]


def _biaxial_estimate(m: dict, ld: dict) -> float:
    return _fc_estimate(m) + BIAXIAL_SLOPE_ESTIMATE * ld["confining"]


@dataclass(frozen=True)
class Kind:
    name: str
    aspect: float                         # height / width of the specimen
    widths: dict                          # profile -> specimen width (m); Brazilian: the disc diameter
    strength: Callable[[dict, dict], float]   # (micro, loading) -> estimated peak stress (Pa)
    parse: Callable[[dict, dict, dict], None]  # (result, loading, out): adds the macro properties to out
    outputs: dict                         # macro property -> (results column, factor from SI)
    summary: Callable[[dict], list]       # macro properties -> the parts of `slt run`'s line
    takes: tuple = ()                     # what a calibration set takes from this test (calibrate.verify)
    peak_strain_factor: float = 1.0       # estimated peak strain = factor * strength / E
    loads_width: bool = False             # the loaded length is the width (shear box), else the height
    disc: bool = False                    # the specimen is the disc inscribed in its square packing
    loading: tuple = ()                   # the loading parameters its template reads (others: refused by slt run)
    template: str = field(default="")

    def __post_init__(self):
        if not self.template:
            object.__setattr__(self, "template", f"{self.name}.py.j2")

    @property
    def usable_fraction(self) -> float:
        """The share of the packing's area that the specimen keeps (a disc holds pi/4 of its square)."""
        return math.pi / 4.0 if self.disc else 1.0


class Registry:
    """Test kinds by name (``scenes.Scenes`` adds the three calls the runner makes for a spec)."""

    def __init__(self, kinds):
        self._kinds = {k.name: k for k in kinds}

    @property
    def names(self) -> tuple:
        return tuple(self._kinds)

    def __contains__(self, name) -> bool:
        return name in self._kinds

    def __iter__(self) -> Iterator[Kind]:
        return iter(self._kinds.values())

    def __getitem__(self, name: str) -> Kind:
        try:
            return self._kinds[name]
        except KeyError:
            raise InputError(f"unknown test {name!r}; choose one of {', '.join(self._kinds)}") from None

    def outputs(self) -> dict:
        """Every kind's macro-property columns, in registry order (the results table's outputs)."""
        out: dict = {}
        for k in self:
            for name, col in k.outputs.items():
                out.setdefault(name, col)
        return out


# -- parsers (definitions in parse.py's docstring) --------------------------------------------------
def _parse_tension(res, loading, out):
    (stress,) = need(res, "axial_stress")
    out["sigma_t"] = float(np.max(stress))


def _parse_brazilian(res, loading, out):
    sp = res["specimen"]
    diameter = float(sp.get("diameter", sp.get("width", math.nan)))
    if "force" in res["series"]:
        (force,) = need(res, "force")
        f_peak = float(np.max(force))
        out["force_peak"] = f_peak
        out["sigma_t"] = eq.brazilian_stress(f_peak, diameter)
    else:
        (stress,) = need(res, "axial_stress")
        out["sigma_t"] = float(np.max(stress))
    out["diameter"] = diameter


def _parse_ucs(res, loading, out):
    stress, strain, lateral = need(res, "axial_stress", "axial_strain", "lateral_strain")
    bulk = res["series"].get("axial_strain_bulk")
    out["fc"] = float(np.max(stress))
    out.update(elastic_window(stress, strain, lateral, bulk, broken=broken_bonds(res["series"])))
    if out["stop_reason"] == "elastic-range-measured":
        out["fc_is_lower_bound"] = True


def _parse_shear(res, loading, out):
    tau, sigma = need(res, "shear_stress", "normal_stress")
    ipk = int(np.argmax(tau))
    out["tau_peak"] = float(tau[ipk])
    out["normal_stress"] = float(loading.get("normal_stress", math.nan))
    out["normal_stress_at_peak"] = float(sigma[ipk])
    out["normal_stress_mean"] = float(np.mean(sigma[: ipk + 1]))  # how well the platen held it


def _parse_biaxial(res, loading, out):
    s1, s3 = need(res, "axial_stress", "lateral_stress")
    confining = float(loading.get("confining", math.nan))
    dev = s1 - confining
    ipk = int(np.argmax(dev))
    out["peak_deviator"] = float(dev[ipk])
    out["sigma1_peak"] = float(s1[ipk])
    out["confining"] = confining
    out["confining_at_peak"] = float(s3[ipk])
    out["confining_mean"] = float(np.mean(s3[: ipk + 1]))
    out["confining_mean_loading"] = float(np.mean(s3))
    if confining > 0:
        out["confining_error_max"] = float(np.max(np.abs(s3[: ipk + 1] / confining - 1.0)))


# -- summaries (`slt run`'s line) -------------------------------------------------------------------
def _sum_tensile(p):
    from ..units import fmt_mpa
    return [f"sigma_t {fmt_mpa(p['sigma_t'])}"]


def _sum_ucs(p):
    from ..units import fmt_gpa, fmt_mpa
    fc = (f"fc >= {fmt_mpa(p['fc'])} (lower bound: elastic-only run, stopped at first damage)"
          if p.get("fc_is_lower_bound") else f"fc {fmt_mpa(p['fc'])}")  # the peak was never reached
    return [fc,
            f"E {fmt_gpa(p['E'])}" if math.isfinite(p["E"]) else "E n/a",
            f"nu {p['nu']:.3f}" if math.isfinite(p["nu"]) else "nu n/a"]


def _sum_shear(p):
    from ..units import fmt_mpa
    return [f"tau_peak {fmt_mpa(p['tau_peak'])} at sigma_n {fmt_mpa(p['normal_stress'])}"]


def _sum_biaxial(p):
    from ..units import fmt_mpa
    return [f"peak deviator {fmt_mpa(p['peak_deviator'])}, sigma1 {fmt_mpa(p['sigma1_peak'])} "
            f"at sigma3 {fmt_mpa(p['confining'])}"]


def _widths(smoke, fast, paper=50e-3) -> dict:
    return {"smoke": smoke, "fast": fast, "paper": paper}


MPA, GPA = 1e-6, 1e-9
KINDS = Registry([
    Kind("tension", aspect=2.0, widths=_widths(8e-3, 20e-3),
         strength=_tension_estimate,
         parse=_parse_tension, outputs={"sigma_t": ("sigma_t_MPa", MPA)}, summary=_sum_tensile),
    # the platen strain at failure is ~3x sigma_t / E (the load concentrates at the platens)
    Kind("brazilian", aspect=1.0, widths=_widths(10e-3, 25e-3),
         strength=_brazilian_estimate,
         parse=_parse_brazilian, outputs={"sigma_t": ("sigma_t_MPa", MPA)}, summary=_sum_tensile,
         takes=("sigma_t",), peak_strain_factor=3.0, disc=True),
    Kind("ucs", aspect=1.0, widths=_widths(10e-3, 25e-3),
         strength=_fc_estimate,
         parse=_parse_ucs, outputs={"fc": ("fc_MPa", MPA), "E": ("E_GPa", GPA), "nu": ("nu", 1.0),
                  "E_window_top": ("E_window_top", 1.0)},  # where E's window ended (fraction of fc)
         summary=_sum_ucs, takes=("fc", "E", "nu"), loading=("elastic_only",)),
    # a shear box deforms in shear (G ~ E / 2.5): its peak "strain" (displacement / width) is larger
    Kind("shear", aspect=1.0, widths=_widths(10e-3, 25e-3),
         strength=_shear_estimate,
         parse=_parse_shear, outputs={"tau_peak": ("tau_peak_MPa", MPA)}, summary=_sum_shear,
         peak_strain_factor=2.5, loads_width=True, loading=("normal_stress",)),
    # smoke 12 mm, not 8: the smoke biaxial peaks still grew with width at 8 -> 10 -> 12 mm (sigma1 at
    # 1 MPa / fc 0.87 -> 0.93 -> 0.99, 6 seeds; docs/profiles.md), while the UCS square is near its size
    Kind("biaxial", aspect=2.0, widths=_widths(12e-3, 20e-3),
         strength=_biaxial_estimate,
         parse=_parse_biaxial,
         outputs={"peak_deviator": ("peak_deviator_MPa", MPA), "sigma1_peak": ("sigma1_peak_MPa", MPA)},
         summary=_sum_biaxial, takes=("sigma1_peak",), loading=("confining",)),
])
