"""Macro properties from a run's result.h5 (the layout of docs/architecture.md), SI units.

Definitions (they are the ones reported everywhere in slt):
- tension: sigma_t = peak axial stress (grip force / (width * t)).
- brazilian: sigma_t = 2 F_peak / (pi D t) (equations.brazilian_stress), F the mean platen force, D the
  disc diameter.
- ucs: fc = peak axial stress; E = secant modulus on the rising branch (stresses interpolated
  linearly between samples), on the platen strain, as PFC papers measure it, from 20% of the peak to
  the lower of 50% of the peak and the crack-initiation stress: the last sample before the first bond
  break seen above 20% (/series/broken_normal + broken_shear), the window at least 5% of the peak
  wide; nu = -d(lateral strain)/d(axial strain) over the same window, both from the homogeneous
  strain of all disks (``axial_strain_bulk``; the platen strain contains the disk-platen contact
  compliance, which would bias nu).  Why the window ends at the first break: one broken bond can let
  an edge fragment of a smoke specimen spall, which the secant counted as elastic (nu 0.67-1.05 for
  0.17-0.20; engine/series.py ``elastic_window``; measured effect in docs/cbm-on-yade.md, "Elastic
  window").  ``E_window_top`` = the window's upper end (fraction of the peak).  Elastic-only runs
  (stopped at first damage) use the largest stress reached as the peak.  ``E_bulk`` is E on the bulk
  strain.
- shear: tau_peak = peak shear stress; normal_stress = the pressure platen's target (loading.normal_stress);
  normal_stress_at_peak = the measured one; normal_stress_mean = its mean up to the peak.
- biaxial: peak_deviator = max(sigma1 - confining); sigma1_peak at that sample; confining = target;
  confining_at_peak / confining_mean = the measured lateral stress at / up to the peak;
  confining_mean_loading = its mean over the whole loading; confining_error_max = the largest
  |sigma3 / confining - 1| up to the peak (pressure walls: < 2% at 3-10 MPa; at 1 MPa single
  samples stray by tens of % at bursts; each sample is the mean over its interval; docs/profiles.md).
"""

from __future__ import annotations

import math

from ..errors import ParseError
from .kinds import KINDS
from .series import E_WINDOW, elastic_window, read_result, stored_spec, text  # noqa: F401 (the parser's API)


def macro_properties(h5_path, kinds=KINDS) -> dict:
    """The macro properties of one run (see the module docstring), plus status and bookkeeping;
    the kind's own part comes from its parser in the registry ``kinds``."""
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
        "stop_reason": text(a.get("stop_reason", "")),
    }
    if a["status"] != "ok":
        if not out["reason"]:
            out["reason"] = "failed without a recorded reason"
        return out
    if kind not in kinds:
        raise ParseError(f"{res['path']}: unknown test kind {kind!r}")
    kinds[kind].parse(res, stored_spec(res).get("loading", {}), out)
    return out
