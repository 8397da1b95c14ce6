"""Macro properties from a run's result.h5 (the layout of docs/architecture.md), SI units.

Definitions (they are the ones reported everywhere in slt):
- tension: sigma_t = peak axial stress (grip force / (width * t)).
- brazilian: sigma_t = 2 F_peak / (pi D t), F the mean platen force, D the disc diameter.
- ucs: fc = peak axial stress; E = secant modulus between 20% and 50% of the peak on the rising
  branch (stresses interpolated linearly between samples), on the platen strain, as PFC papers
  measure it; nu = -d(lateral strain)/d(axial strain) over the same window, both from the
  homogeneous strain of all disks (``axial_strain_bulk``; the platen strain contains the disk-platen
  contact compliance, which would bias nu).  Elastic-only runs (stopped at first damage) use 20%-50%
  of the largest stress reached.  ``E_bulk`` is E on the bulk strain.
- shear: tau_peak = peak shear stress; normal_stress = the pressure platen's target (loading.normal_stress);
  normal_stress_at_peak = the measured one; normal_stress_mean = its mean up to the peak.
- biaxial: peak_deviator = max(sigma1 - confining); sigma1_peak at that sample; confining = target;
  confining_at_peak / confining_mean = the measured lateral stress at / up to the peak;
  confining_mean_loading = its mean over the whole loading; confining_error_max = the largest
  |sigma3 / confining - 1| up to the peak (pressure walls: < 2% at 3-10 MPa; at 1 MPa single
  samples stray by tens of % at bursts; each sample is the mean over its interval; docs/profiles.md).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import InputError, ParseError

E_WINDOW = (0.2, 0.5)   # fractions of the peak stress between which E and nu are measured


def _text(v) -> str:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.shape == ():
        return _text(v.item())
    return str(v)


def _scalar(v):
    if isinstance(v, np.generic):
        return v.item()
    return v


def read_result(h5_path) -> dict:
    """Root attributes, /specimen attributes and /series arrays of a result file."""
    import h5py

    path = Path(h5_path)
    if not path.exists():
        raise ParseError(f"{path}: result file not found (the run did not finish; rerun it)")
    try:
        with h5py.File(path, "r") as f:
            attrs = {k: _scalar(f.attrs[k]) for k in f.attrs}
            specimen = {k: _scalar(f["specimen"].attrs[k]) for k in f["specimen"].attrs} if "specimen" in f else {}
            series = {k: np.asarray(f["series"][k], dtype=float) for k in f["series"]} if "series" in f else {}
    except OSError as err:
        raise ParseError(f"{path}: not a readable HDF5 result file ({err}); delete it and rerun") from err
    for k in ("status", "reason", "kind", "spec"):
        if k in attrs:
            attrs[k] = _text(attrs[k])
    if "status" not in attrs or "kind" not in attrs:
        raise ParseError(f"{path}: result file lacks the 'status' or 'kind' attribute; delete it and rerun")
    return {"path": path, "attrs": attrs, "specimen": specimen, "series": series}


def _need(res: dict, *names: str) -> list[np.ndarray]:
    out = []
    for n in names:
        if n not in res["series"]:
            raise ParseError(f"{res['path']}: /series/{n} is missing (template and parser disagree)")
        out.append(res["series"][n])
    n0 = len(out[0]) if out else 0
    if n0 == 0:
        raise ParseError(f"{res['path']}: /series is empty although the run is marked ok")
    return out


def _spec(res: dict) -> dict:
    try:
        return json.loads(res["attrs"].get("spec", "{}"))
    except json.JSONDecodeError as err:
        raise ParseError(f"{res['path']}: the 'spec' attribute is not JSON ({err})") from err


def _crossing(x: np.ndarray, level: float) -> float:
    """Fractional index where x first reaches level (linear between samples), NaN if never."""
    above = np.nonzero(x >= level)[0]
    if len(above) == 0:
        return math.nan
    i = int(above[0])
    if i == 0:
        return 0.0
    x0, x1 = x[i - 1], x[i]
    return (i - 1) + (level - x0) / (x1 - x0) if x1 != x0 else float(i)


def _at(y: np.ndarray, fi: float) -> float:
    if math.isnan(fi):
        return math.nan
    i = int(math.floor(fi))
    if i >= len(y) - 1:
        return float(y[-1])
    t = fi - i
    return float(y[i] * (1 - t) + y[i + 1] * t)


def elastic_window(stress: np.ndarray, strain: np.ndarray, lateral=None, axial_bulk=None,
                   window=E_WINDOW) -> dict:
    """Secant E (and nu) between window[0] and window[1] of the peak, on the rising branch."""
    ipk = int(np.argmax(stress))
    peak = float(stress[ipk])
    rising = stress[: ipk + 1]
    lo = _crossing(rising, window[0] * peak)
    hi = _crossing(rising, window[1] * peak)
    out = {"E": math.nan, "nu": math.nan, "E_bulk": math.nan}
    if math.isnan(lo) or math.isnan(hi) or hi <= lo:
        return out
    ds = (window[1] - window[0]) * peak
    de = _at(strain, hi) - _at(strain, lo)
    if de > 0:
        out["E"] = ds / de
    if axial_bulk is not None:
        dab = _at(axial_bulk, hi) - _at(axial_bulk, lo)
        if dab > 0:
            out["E_bulk"] = ds / dab
            if lateral is not None:
                out["nu"] = -(_at(lateral, hi) - _at(lateral, lo)) / dab
    elif lateral is not None and de > 0:
        out["nu"] = -(_at(lateral, hi) - _at(lateral, lo)) / de
    return out


def macro_properties(h5_path) -> dict:
    """The macro properties of one run (see the module docstring), plus status and bookkeeping."""
    res = read_result(h5_path)
    a, sp = res["attrs"], res["specimen"]
    kind = a["kind"]
    out = {
        "kind": kind,
        "status": a["status"],
        "reason": a.get("reason", ""),
        "path": str(res["path"]),
        "coordination": float(sp.get("coordination", math.nan)),
        "n_disks": int(sp.get("n_disks", 0)),
        "n_bonds": int(sp.get("n_bonds", 0)),
        "steps": int(a.get("steps", 0)),
        "wall_time": float(a.get("wall_time", math.nan)),
        "stop_reason": _text(a.get("stop_reason", "")),
    }
    if a["status"] != "ok":
        if not out["reason"]:
            out["reason"] = "failed without a recorded reason"
        return out
    spec = _spec(res)
    loading = spec.get("loading", {})
    if kind == "tension":
        (stress,) = _need(res, "axial_stress")
        out["sigma_t"] = float(np.max(stress))
    elif kind == "brazilian":
        diameter = float(sp.get("diameter", sp.get("width", math.nan)))
        if "force" in res["series"]:
            (force,) = _need(res, "force")
            f_peak = float(np.max(force))
            out["force_peak"] = f_peak
            out["sigma_t"] = 2.0 * f_peak / (math.pi * diameter * 1.0)
        else:
            (stress,) = _need(res, "axial_stress")
            out["sigma_t"] = float(np.max(stress))
        out["diameter"] = diameter
    elif kind == "ucs":
        stress, strain, lateral = _need(res, "axial_stress", "axial_strain", "lateral_strain")
        bulk = res["series"].get("axial_strain_bulk")
        out["fc"] = float(np.max(stress))
        out.update(elastic_window(stress, strain, lateral, bulk))
        if out["stop_reason"] == "elastic-range-measured":
            out["fc_is_lower_bound"] = True
    elif kind == "shear":
        tau, sigma = _need(res, "shear_stress", "normal_stress")
        ipk = int(np.argmax(tau))
        out["tau_peak"] = float(tau[ipk])
        out["normal_stress"] = float(loading.get("normal_stress", math.nan))
        out["normal_stress_at_peak"] = float(sigma[ipk])
        out["normal_stress_mean"] = float(np.mean(sigma[: ipk + 1]))  # how well the servo held it
    elif kind == "biaxial":
        s1, s3 = _need(res, "axial_stress", "lateral_stress")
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
    else:
        raise ParseError(f"{res['path']}: unknown test kind {kind!r}")
    return out


def mohr_coulomb(normal_stresses, peaks) -> tuple[float, float]:
    """Least-squares line tau = c + sigma tan(phi) through (normal stress, peak shear stress) pairs.

    Returns (c in Pa, phi in radians).  Needs at least two distinct normal stresses.
    """
    s = np.asarray(normal_stresses, dtype=float)
    t = np.asarray(peaks, dtype=float)
    if s.shape != t.shape or s.ndim != 1:
        raise InputError("mohr_coulomb: normal stresses and peaks must be two lists of equal length")
    ok = np.isfinite(s) & np.isfinite(t)
    s, t = s[ok], t[ok]
    if len(np.unique(s)) < 2:
        raise InputError("mohr_coulomb: needs peaks at two or more different normal stresses")
    slope, intercept = np.polyfit(s, t, 1)
    return float(intercept), float(math.atan(slope))


def mohr_coulomb_principal(confinings, sigma1_peaks) -> tuple[float, float]:
    """c, phi from biaxial peaks: sigma1 = 2c tan(45+phi/2) + sigma3 tan^2(45+phi/2) (eq. 23)."""
    s3 = np.asarray(confinings, dtype=float)
    s1 = np.asarray(sigma1_peaks, dtype=float)
    if len(np.unique(s3)) < 2:
        raise InputError("mohr_coulomb_principal: needs peaks at two or more confining stresses")
    slope, intercept = np.polyfit(s3, s1, 1)
    if slope <= 0:
        raise InputError("mohr_coulomb_principal: sigma1 does not grow with confinement; no friction angle")
    k = math.sqrt(slope)  # tan(45 + phi/2)
    phi = 2.0 * (math.atan(k) - math.pi / 4.0)
    return float(intercept / (2.0 * k)), float(phi)
