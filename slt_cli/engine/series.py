"""Reading a run's result.h5 (the layout of docs/architecture.md) and measuring its curves.

``read_result`` returns the root attributes, the /specimen attributes and the /series arrays;
``need`` picks series a parser requires; ``elastic_window`` measures the secant E and nu between two
fractions of the peak, on the rising branch (stresses interpolated linearly between samples), ending
before the first bond break (the rule and why: ``elastic_window``'s docstring).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import ParseError

E_WINDOW = (0.2, 0.5)   # fractions of the peak stress between which E and nu are measured
E_WINDOW_MIN = 0.05     # the narrowest window (fraction of the peak): >= 2 samples at smoke


def text(v) -> str:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.shape == ():
        return text(v.item())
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
            attrs[k] = text(attrs[k])
    if "status" not in attrs or "kind" not in attrs:
        raise ParseError(f"{path}: result file lacks the 'status' or 'kind' attribute; delete it and rerun")
    return {"path": path, "attrs": attrs, "specimen": specimen, "series": series}


def need(res: dict, *names: str) -> list[np.ndarray]:
    out = []
    for n in names:
        if n not in res["series"]:
            raise ParseError(f"{res['path']}: /series/{n} is missing (template and parser disagree)")
        out.append(res["series"][n])
    n0 = len(out[0]) if out else 0
    if n0 == 0:
        raise ParseError(f"{res['path']}: /series is empty although the run is marked ok")
    return out


def stored_spec(res: dict) -> dict:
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


def broken_bonds(series: dict):
    """Bonds broken by each sample (cumulative, both modes: /series/broken_normal + broken_shear), or
    None for a file without the counts (then E and nu use the whole E_WINDOW)."""
    if "broken_normal" not in series or "broken_shear" not in series:
        return None
    return np.asarray(series["broken_normal"], dtype=float) + np.asarray(series["broken_shear"], dtype=float)


def elastic_window(stress: np.ndarray, strain: np.ndarray, lateral=None, axial_bulk=None, broken=None,
                   window=E_WINDOW, min_width=E_WINDOW_MIN) -> dict:
    """Secant E (and nu) on the rising branch, between window[0] and window[1] of the peak, ended
    before bond breakage: with ``broken`` (cumulative broken bonds per sample) the upper end is the
    crack-initiation stress when that is lower, i.e. the last sample before the first bond break seen
    above window[0]; the lower end then moves down to keep min_width (the window does not shrink to
    nothing), but not below window[0] / 2 (the seating toe): then the whole window is kept.  Breaks
    below window[0] are ignored: no window above them avoids their effect.  Why: one broken bond can
    let an edge fragment of a smoke specimen spall, and the secant over it counted that as elastic
    (four smoke UCS runs: nu 0.67-1.05 instead of 0.17-0.20).  Without a break in the window (or
    without ``broken``) the window is window[0]-window[1] exactly.  ``E_window_top``: its upper end
    as a fraction of the peak."""
    ipk = int(np.argmax(stress))
    peak = float(stress[ipk])
    rising = stress[: ipk + 1]
    bottom, top = window
    lo = _crossing(rising, bottom * peak)
    if broken is not None and not math.isnan(lo):
        b = np.asarray(broken, dtype=float)[: ipk + 1]
        first = np.nonzero(b > b[int(math.floor(lo))])[0]  # samples after a break above window[0]
        if len(first) and rising[first[0] - 1] < window[1] * peak:
            top = float(rising[first[0] - 1]) / peak
            bottom = min(window[0], top - min_width)
            if bottom < window[0] / 2:
                bottom, top = window
            lo = _crossing(rising, bottom * peak)
    hi = _crossing(rising, top * peak)
    out = {"E": math.nan, "nu": math.nan, "E_bulk": math.nan, "E_window_top": top}
    if math.isnan(lo) or math.isnan(hi) or hi <= lo:
        return out
    ds = (top - bottom) * peak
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
