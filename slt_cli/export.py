"""Take a calibration away: the final set as ``micro.json``, as a YADE script, as a PFC2D listing.

``report_files(doc, folder)`` is the one hook ``slt calibrate`` calls when it writes its report; ``slt
export REPORT.json`` calls ``write`` on any report.  Three files (docs/export.md):

- ``micro.json``: the final set in SI, every value with its unit, the engine (YADE) version, the
  specimen the set was verified on and what it gave;
- ``final_set_yade.py``: the final set's UCS test on every seed of the report's mean, as one
  self-contained script (``export_yade.py``): Debian's ``/usr/bin/python3.11`` with YADE's py folder on
  PYTHONPATH runs it, no slt needed, and it prints each seed's fc and E and their mean beside the report's;
- ``final_set_pfc2d.txt``: the set as PFC2D (6.0 and later) linear contact bond commands, with the
  CBM <-> YADE mapping.  PFC is commercial: the listing is written from its documentation, not tested.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from . import __version__, export_yade
from .errors import InputError
from .files import write_atomic
from .report_runs import _attrs, _plain, final, final_seeds, final_ucs_run, final_ucs_runs  # noqa: F401 (export's API)

FILES = {"json": "micro.json", "yade": "final_set_yade.py", "pfc2d": "final_set_pfc2d.txt"}
TARGETS = tuple(FILES)

# parameter -> (unit, what it is); the order of micro.json.  Every micro-parameter a spec can hold
# (engine/scenes.py's MICRO_NAMES, tests/test_export.py checks it) and, last, the two DERIVED values.
PARAMETERS = {
    "rmin": ("m", "minimum disk radius Rmin"),
    "ratio": ("1", "Rmax/Rmin (radii uniform in [Rmin, Rmax])"),
    "sigma_cn": ("Pa", "contact bond normal (tensile) strength; bond force = sigma_cn * A"),
    "tau_cs": ("Pa", "contact bond shear strength; bond force = tau_cs * A"),
    "E_c": ("Pa", "contact modulus: kn = E_c * A / L"),
    "kk": ("1", "stiffness ratio kn/ks"),
    "mu": ("1", "friction coefficient after a bond breaks"),
    "porosity": ("1", "2D porosity of the packing"),
    "density": ("kg/m^3", "disk density"),
    "damping": ("1", "local (Cundall) damping"),
    "bond_range": ("1", "bond range gamma: at bonding, every pair with gap <= gamma * (R1 + R2) is bonded "
                        "(0: the touching pairs only)"),
    "cluster_size": ("1", "grain clusters: mean disks per cluster, disks given to the nearest of N/size centres "
                          "drawn from the packing seed (0: no clusters)"),
    "cluster_strength": ("1", "bonds inside a cluster carry this times sigma_cn and tau_cs (1: as the others)"),
    "rolling_stiffness": ("1", "moment-carrying bonds: every disk-disk contact has the rolling stiffness kr = "
                               "rolling_stiffness * ks * R1 * R2 (N m/rad; YADE's alphaKr), an intact bond's moment "
                               "without limit (0: no contact moments, the plain contact bond model)"),
    "rolling_friction": ("1", "a contact without a bond (never bonded, or broken in shear) carries a rolling moment "
                              "of at most rolling_friction * min(R1, R2) * Fn (YADE's etaRoll; 0: it rolls freely)"),
    "rmax": ("m", "maximum disk radius Rmax = Rmin * ratio (derived)"),
    "thickness": ("m", "disk thickness t of the 2D model (a constant of the model)"),
}
DERIVED = ("rmax", "thickness")  # in micro.json for the reader; not inputs of a run's spec
MACRO_UNITS = {"sigma_t": "Pa", "fc": "Pa", "E": "Pa", "nu": "1"}


# --- the report's final set (report_runs.py) --------------------------------------------

def simulated(doc: dict) -> dict:
    """The final set's simulated values as the report gives them: the mean over ``final_seeds`` (a value
    that is not a finite number is left out: it is no measurement)."""
    return {k: v for k, v in final(doc).get("simulated", {}).items() if k in MACRO_UNITS and _finite(v)}


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


# --- micro.json ---------------------------------------------------------------------------

def final_micro(doc: dict, base: Path | None = None) -> dict:
    """Every micro-parameter of the final set (scenes.MICRO_NAMES, SI): those its UCS run was keyed with
    (its result's spec), else the report's set over the defaults.  Checked as a run's spec is: a value a
    run could not have (NaN, E_c <= 0, ...) or a run that disagrees with the report is one InputError."""
    from .engine import scenes

    fin = final(doc)
    given = {k: v for k, v in fin["micro"].items() if k in scenes.MICRO_NAMES}
    where = f"the report's final set {fin.get('set')}"
    profile = doc.get("settings", {}).get("profile")
    profile = profile if profile in scenes.PROFILES else "fast"  # the micro checks do not depend on it
    try:
        micro = scenes.test_spec("ucs", given, profile=profile)["micro"]
    except InputError as err:
        raise InputError(f"{where}: {err}; nothing exported") from None
    except (TypeError, ValueError):
        raise InputError(f"{where}: micro holds a value that is not a number ({given!r}); nothing exported") from None
    attrs, _ = _attrs(final_ucs_run(doc, base))
    if "spec" not in attrs:
        return scenes.micro_values(micro)
    ran, ours = scenes.micro_values(json.loads(attrs["spec"])["micro"]), scenes.micro_values(micro)
    for k in given:
        if not math.isclose(ran[k], ours[k], rel_tol=1e-12):
            raise InputError(f"{where}: micro.{k} {given[k]!r} differs from its UCS run's {ran[k]!r}: the report "
                             "and its runs do not belong together; nothing exported")
    return ran


def micro_doc(doc: dict, base: Path | None = None) -> dict:
    from .equations import THICKNESS

    fin = final(doc)
    values = final_micro(doc, base)
    result = final_ucs_run(doc, base)
    attrs, specimen = _attrs(result)
    values = {**values, "rmax": values["rmin"] * values["ratio"], "thickness": THICKNESS}
    s = doc.get("settings", {})

    def entry(k):
        unit, meaning = PARAMETERS.get(k, ("?", "(no description: add it to slt_cli/export.py PARAMETERS)"))
        return {"value": values[k], "unit": unit, "meaning": meaning, **({"derived": True} if k in DERIVED else {})}

    order = [k for k in PARAMETERS if k in values] + [k for k in values if k not in PARAMETERS]
    return {
        "format": "slt micro-parameters 1",
        "rock": doc.get("name"),
        "set": fin.get("set"),
        "converged": doc.get("converged"),
        "contact_model": "PFC2D contact bond model (CBM), eqs. 3-5 of the paper; on YADE: CohFrictMat "
                         "disks with per-contact kn, ks and bond strengths (docs/export.md)",
        "engine": {"name": "YADE", "version": attrs.get("yade_version", "unknown"),
                   "template_hash": attrs.get("template_hash")},
        "slt_version": __version__,
        "tables": doc.get("tables"),
        "profile": s.get("profile"),
        "seed": s.get("seed"),
        "seeds": final_seeds(doc),
        "parameters": {k: entry(k) for k in order},
        "simulated": {k: {"value": float(v), "unit": MACRO_UNITS.get(k, "")} for k, v in simulated(doc).items()},
        "simulated_by_seed": {str(sd): {k: float(v) for k, v in vals.items() if k in MACRO_UNITS and _finite(v)}
                              for sd, vals in (fin.get("by_seed") or {}).items()},
        "ucs_specimen": {k: specimen[k] for k in ("width", "height", "n_disks", "n_bonds", "porosity",
                                                  "coordination") if k in specimen},
        "notes": "SI units. A = 2 min(R1, R2) t, L = R1 + R2. The parameters not marked 'derived' are a run's "
                 "micro-parameters: with 'profile' and a seed of 'seeds' they make the spec (and run key) of the "
                 "report's runs. 'simulated' is the mean over 'seeds' (as the report), 'simulated_by_seed' each "
                 "seed's runs at this profile; another packing (seed) or specimen size scatters them. "
                 "'ucs_specimen' is the first seed's.",
    }


# --- final_set_yade.py (export_yade.py) ------------------------------------------------

def yade_script(doc: dict, base: Path | None = None) -> str:
    return export_yade.yade_script(doc, base)


# --- the PFC2D listing --------------------------------------------------------------------

PFC2D = '''\
; final_set_pfc2d.txt -- written by slt {version} (slt export) for "{rock}" ({set}, calibrated on YADE
; {yade}, profile {profile}, seed {seed}).  NOT TESTED IN PFC: PFC2D is commercial; these commands follow
; the PFC2D 6.0/7.0 documentation of the linear contact bond model (linearcbond).  Mapping: docs/export.md.
;
; The calibrated set (SI), every micro-parameter of micro.json:
{parameters}
; Per contact (eqs. 3-5): A = 2 min(R1,R2) t, L = R1 + R2, kn = E_c A / L, ks = kn / kk,
;   tensile bond strength sigma_cn A, shear bond strength tau_cs A (forces), friction mu once broken.
; PFC2D's deformability method gives exactly this kn and ks (emod = E_c, kratio = kk), and cb_strength
; takes the strengths as stresses over the same A.
{unmapped};
; 1. Disks (your own genesis: radii uniform in [Rmin, Rmax] at the porosity above), then:
ball attribute density {density:g} damp {damping:g}
;
; 2. The contact bond model on every ball-ball contact, present (apply) and future (cmat){proximity_note}:
contact cmat default type ball-ball model linearcbond method deformability emod {E_c:.10g} kratio {kk:.10g} ...
    property fric {mu:g}{proximity}
contact cmat apply
;
; 3. Bond the contacts within the bond range, then give the bonds their strengths (stresses over A).
{gap_note}
contact method bond gap {gap:.10g} range contact type 'ball-ball'
contact method cb_strength tensile {sigma_cn:.10g} shear {tau_cs:.10g} range contact type 'ball-ball'
;
; 4. Platens (walls) for a UCS: slt's are frictionless with kn = 2 E_c t (PFC5's ball-facet
;    deformability: A = 2 R t, L = R); loading rate: docs/profiles.md (quasi-static criterion).
'''
# the micro.json parameters the commands above carry (the rest get a comment line saying so)
PFC2D_MAPPED = ("rmin", "ratio", "rmax", "porosity", "density", "damping", "E_c", "kk", "mu", "sigma_cn",
                "tau_cs", "bond_range", "thickness")
# why an unmapped parameter has no command, where there is more to say than NO_PFC2D
NO_PFC2D = "no PFC equivalent in this listing"
PFC2D_UNMAPPED = {
    "rolling_stiffness": "linearcbond carries no moment. The nearest PFC models: rrlinear (rolling resistance "
                         "kr = ks Rbar^2, Rbar = R1 R2 / (R1 + R2); no bond) and linearpbond (a parallel bond's "
                         "moment, with a moment strength this model has not)",
    "rolling_friction": "rrlinear's rr_fric mu_r limits the rolling moment to mu_r Rbar Fn; slt's limit "
                        "rolling_friction min(R1, R2) Fn is that with mu_r = rolling_friction (R1 + R2) / max(R1, R2)",
}


def pfc2d_gap(v: dict) -> float:
    """PFC's bond gap is one length; slt's range is gamma times each pair's R1 + R2: the mean pair's
    (Rmin + Rmax, radii uniform) is the nearest single length."""
    return v["bond_range"] * (v["rmin"] + v["rmax"])


def pfc2d_listing(doc: dict, base: Path | None = None) -> str:
    m = micro_doc(doc, base)
    v = {k: p["value"] for k, p in m["parameters"].items()}
    s = doc.get("settings", {})
    rows = [f";   {k} = {p['value']:.10g} {p['unit']}  ({p['meaning']})" for k, p in m["parameters"].items()]
    unmapped = [k for k in m["parameters"] if k not in PFC2D_MAPPED]
    gap = pfc2d_gap(v)
    if gap > 0:
        gap_note = (f"; bond_range {v['bond_range']:g}: slt bonds a pair when its gap <= {v['bond_range']:g} (R1 + R2), "
                    "a range relative to each pair; PFC's gap is one\n; length for every pair, here "
                    f"{v['bond_range']:g} (Rmin + Rmax), the mean pair's: no PFC equivalent for pairs of other sizes.")
    else:
        gap_note = "; bond_range 0: the touching contacts only (slt's gap <= 0 (R1 + R2) maps exactly)."
    return PFC2D.format(
        version=__version__, rock=doc.get("name"), set=m["set"], yade=m["engine"]["version"],
        profile=s.get("profile"), seed=s.get("seed"), parameters="\n".join(rows),
        unmapped="".join(f"; {k}: no PFC2D command below ({PFC2D_UNMAPPED.get(k, NO_PFC2D)})\n" for k in unmapped),
        gap=gap, gap_note=gap_note,
        proximity=f" proximity {gap:.10g}" if gap > 0 else "",
        proximity_note=", contacts made up to the bond gap" if gap > 0 else "", **v)


# --- writing ------------------------------------------------------------------------------

def texts(doc: dict, targets=TARGETS, base: Path | None = None) -> dict[str, str]:
    """target -> the file's text; an InputError before anything is written if one cannot be made."""
    made = {}
    for t in targets:
        if t == "json":
            made[t] = json.dumps(micro_doc(doc, base), indent=2, allow_nan=False) + "\n"
        elif t == "yade":
            made[t] = yade_script(doc, base)
        else:
            made[t] = pfc2d_listing(doc, base)
    return made


def write(doc: dict, folder: Path, targets=TARGETS, base: Path | None = None) -> dict[str, Path]:
    """Write the chosen files into folder (atomically each, and none when one cannot be made); returns
    target -> path."""
    made = texts(doc, targets, base)
    folder.mkdir(parents=True, exist_ok=True)
    return {t: write_atomic(folder / FILES[t], text) for t, text in made.items()}


def report_files(doc: dict, folder: Path) -> dict:
    """The hook of calibrate's report writer: each file, or why it could not be written (never raises)."""
    out = {"files": {}, "skipped": {}}
    for t in TARGETS:
        try:
            out["files"][t] = write(doc, folder, (t,), base=folder)[t].name
        except InputError as err:
            out["skipped"][t] = str(err)
    return out


def load_report(path: str | Path) -> dict:
    p = Path(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: no such report (slt calibrate writes report.json)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: not a readable report.json ({str(err)[:120]})") from None
    if not isinstance(doc, dict) or "final" not in doc:
        raise InputError(f"{path}: not a report of slt calibrate (no 'final' set); an --analytic result "
                         "has no verified set to export")
    why = _damaged(doc)
    if why:
        raise InputError(f"{path}: a damaged report: {why}; rerun slt calibrate to write it again")
    return doc


def _damaged(doc: dict) -> str:
    """What of a report's shape export relies on is wrong ('' when nothing)."""
    fin = doc["final"]
    if fin is None:
        return ""  # no final set: final() says so
    if not isinstance(fin, dict):
        return f"'final' is a {type(fin).__name__}, not a mapping"
    if not isinstance(fin.get("micro", {}), dict):
        return f"'final.micro' is a {type(fin['micro']).__name__}, not a mapping"
    seeds = fin.get("seeds", [])
    if seeds is not None and (not isinstance(seeds, list)
                              or not all(isinstance(x, int) and not isinstance(x, bool) for x in seeds)):
        return f"'final.seeds' must be a list of whole numbers, got {str(seeds)[:60]}"
    for key, kind in (("settings", dict), ("runs", list)):
        if key in doc and not isinstance(doc[key], kind):
            return f"'{key}' is a {type(doc[key]).__name__}, not a {'mapping' if kind is dict else 'list'}"
    return ""
