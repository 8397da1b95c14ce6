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
from pathlib import Path

from . import __version__
from .errors import InputError
from .files import write_atomic

FILES = {"json": "micro.json", "yade": "final_set_yade.py", "pfc2d": "final_set_pfc2d.txt"}
TARGETS = tuple(FILES)

# parameter -> (unit, what it is); the order of micro.json
PARAMETERS = {
    "rmin": ("m", "minimum disk radius Rmin"),
    "ratio": ("1", "Rmax/Rmin (radii uniform in [Rmin, Rmax])"),
    "rmax": ("m", "maximum disk radius Rmax = Rmin * ratio"),
    "sigma_cn": ("Pa", "contact bond normal (tensile) strength; bond force = sigma_cn * A"),
    "tau_cs": ("Pa", "contact bond shear strength; bond force = tau_cs * A"),
    "E_c": ("Pa", "contact modulus: kn = E_c * A / L"),
    "kk": ("1", "stiffness ratio kn/ks"),
    "mu": ("1", "friction coefficient after a bond breaks"),
    "porosity": ("1", "2D porosity of the packing"),
    "density": ("kg/m^3", "disk density"),
    "damping": ("1", "local (Cundall) damping"),
    "thickness": ("m", "disk thickness t of the 2D model"),
}
MACRO_UNITS = {"sigma_t": "Pa", "fc": "Pa", "E": "Pa", "nu": "1"}


# --- finding the final set's runs ---------------------------------------------------------

def final(doc: dict) -> dict:
    fin = doc.get("final")
    if not fin or not fin.get("micro"):
        raise InputError("the report has no final set (every run failed?): nothing to export")
    return fin


def final_seeds(doc: dict) -> list[int]:
    """The seeds the report's final values are the mean of (the settings' first seed for older reports)."""
    seeds = final(doc).get("seeds") or [doc.get("settings", {}).get("seed")]
    return [int(s) for s in seeds if s is not None]


def simulated(doc: dict) -> dict:
    """The final set's simulated values as the report gives them: the mean over ``final_seeds``."""
    return {k: v for k, v in final(doc).get("simulated", {}).items() if k in MACRO_UNITS and v is not None}


def _resolve(path: str | None, base: Path | None, doc: dict) -> Path | None:
    """A run path of the report: absolute, or relative to the report's folder, the runs' folder or cwd."""
    if not path:
        return None
    p = Path(path)
    if p.is_absolute():
        return p if p.exists() else None
    out = doc.get("settings", {}).get("out")
    for root in (base, Path(out) if out else None, Path.cwd()):
        if root is not None and (root / p).exists():
            return (root / p).resolve()
    return None


def final_ucs_runs(doc: dict, base: Path | None = None) -> dict[int, Path]:
    """seed -> result.h5 of the final set's UCS run on each of ``final_seeds``; an InputError names the
    first seed whose run the report does not point at, or that is gone."""
    name, seeds = final(doc).get("set"), final_seeds(doc)
    found = {}
    for rec in doc.get("runs", []):
        if rec.get("set") != name or rec.get("status") != "ok":
            continue
        if rec.get("kind", rec.get("test")) == "ucs" or rec.get("test") == "ucs":
            seed = rec.get("seed", seeds[0] if len(seeds) == 1 else None)
            path = _resolve(rec.get("path"), base, doc)
            if seed in seeds and path is not None:
                found.setdefault(int(seed), path)
    missing = [s for s in seeds if s not in found]
    if missing:
        raise InputError(f"the final set's UCS run on seed {missing[0]} (result.h5 and script.py) is not where "
                         "the report says; rerun slt calibrate with the same --out to make it again")
    return {s: found[s] for s in seeds}


def final_ucs_run(doc: dict, base: Path | None = None) -> Path | None:
    """result.h5 of the final set's UCS run on its first seed, or None."""
    try:
        return next(iter(final_ucs_runs(doc, base).values()))
    except InputError:
        return None


def _attrs(result: Path | None) -> tuple[dict, dict]:
    """(root attributes, /specimen attributes) of a result file, empty without one."""
    if result is None:
        return {}, {}
    import h5py
    with h5py.File(result, "r") as f:
        return _plain(f.attrs), _plain(f["specimen"].attrs) if "specimen" in f else {}


def _plain(attrs) -> dict:
    """HDF5 attributes as Python values (str, int, float)."""
    return {k: (v.decode() if isinstance(v, bytes) else v.item() if hasattr(v, "item") else v)
            for k, v in attrs.items()}


# --- micro.json ---------------------------------------------------------------------------

def micro_doc(doc: dict, base: Path | None = None) -> dict:
    from .engine.scenes import MICRO_DEFAULTS
    from .equations import THICKNESS

    fin = final(doc)
    result = final_ucs_run(doc, base)
    attrs, specimen = _attrs(result)
    spec = json.loads(attrs["spec"]) if "spec" in attrs else {}
    values = {**MICRO_DEFAULTS, **spec.get("micro", {}), **fin["micro"], "thickness": THICKNESS}
    values["rmax"] = values["rmin"] * values["ratio"]
    s = doc.get("settings", {})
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
        "parameters": {k: {"value": float(values[k]), "unit": u, "meaning": m} for k, (u, m) in PARAMETERS.items()},
        "simulated": {k: {"value": float(v), "unit": MACRO_UNITS.get(k, "")} for k, v in simulated(doc).items()},
        "simulated_by_seed": {str(sd): {k: float(v) for k, v in vals.items() if k in MACRO_UNITS and v is not None}
                              for sd, vals in (fin.get("by_seed") or {}).items()},
        "ucs_specimen": {k: specimen[k] for k in ("width", "height", "n_disks", "n_bonds", "porosity",
                                                  "coordination") if k in specimen},
        "notes": "SI units. A = 2 min(R1, R2) t, L = R1 + R2. 'simulated' is the mean over 'seeds' (as the "
                 "report), 'simulated_by_seed' each seed's runs at this profile; another packing (seed) or "
                 "specimen size scatters them. 'ucs_specimen' is the first seed's.",
    }


# --- final_set_yade.py (export_yade.py) ------------------------------------------------

def packing_literal(path: Path, indent: int = 4) -> tuple[str, int]:
    """The packing file as a Python literal (repr floats: the round trip is exact)."""
    import h5py
    with h5py.File(path, "r") as f:
        disks = {k: [float(v) for v in f["disks/" + k][...]] for k in ("x", "y", "r")}
        attrs = _plain(f.attrs)
    pad = " " * indent
    lines = ["{"]
    for k, vals in disks.items():
        lines.append(f"{pad}    {k!r}: [")
        for i in range(0, len(vals), 4):
            lines.append(f"{pad}        " + ", ".join(repr(v) for v in vals[i:i + 4]) + ",")
        lines.append(f"{pad}    ],")
    lines.append(f"{pad}    'attrs': {attrs!r},")
    lines.append(pad + "}")
    return "\n".join(lines), len(disks["x"])


def yade_script(doc: dict, base: Path | None = None) -> str:
    from .export_yade import yade_script as script
    return script(doc, base)


# --- the PFC2D listing --------------------------------------------------------------------

PFC2D = '''\
; final_set_pfc2d.txt -- written by slt {version} (slt export) for "{rock}" ({set}, calibrated on YADE
; {yade}, profile {profile}, seed {seed}).  NOT TESTED IN PFC: PFC2D is commercial; these commands follow
; the PFC2D 6.0/7.0 documentation of the linear contact bond model (linearcbond).  Mapping: docs/export.md.
;
; The calibrated set (SI):
;   Rmin {rmin:.10g} m, Rmax {rmax:.10g} m (Rmax/Rmin {ratio:g}), porosity {porosity:g}, density {density:g} kg/m^3
;   E_c {E_c:.10g} Pa, kk = kn/ks {kk:.10g}, sigma_cn {sigma_cn:.10g} Pa, tau_cs {tau_cs:.10g} Pa, mu {mu:g}
;   local damping {damping:g}, disk thickness {thickness:g} m
; Per contact (eqs. 3-5): A = 2 min(R1,R2) t, L = R1 + R2, kn = E_c A / L, ks = kn / kk,
;   tensile bond strength sigma_cn A, shear bond strength tau_cs A (forces), friction mu once broken.
; PFC2D's deformability method gives exactly this kn and ks (emod = E_c, kratio = kk), and cb_strength
; takes the strengths as stresses over the same A.
;
; 1. Disks (your own genesis: radii uniform in [Rmin, Rmax] at the porosity above), then:
ball attribute density {density:g} damp {damping:g}
;
; 2. The contact bond model on every ball-ball contact, present (apply) and future (cmat):
contact cmat default type ball-ball model linearcbond method deformability emod {E_c:.10g} kratio {kk:.10g} ...
    property fric {mu:g}
contact cmat apply
;
; 3. Bond the touching contacts, then give the bonds their strengths (stresses over A):
contact method bond gap 0.0 range contact type 'ball-ball'
contact method cb_strength tensile {sigma_cn:.10g} shear {tau_cs:.10g} range contact type 'ball-ball'
;
; 4. Platens (walls) for a UCS: slt's are frictionless with kn = 2 E_c t (PFC5's ball-facet
;    deformability: A = 2 R t, L = R); loading rate: docs/profiles.md (quasi-static criterion).
'''


def pfc2d_listing(doc: dict, base: Path | None = None) -> str:
    m = micro_doc(doc, base)
    v = {k: p["value"] for k, p in m["parameters"].items()}
    s = doc.get("settings", {})
    return PFC2D.format(version=__version__, rock=doc.get("name"), set=m["set"], yade=m["engine"]["version"],
                        profile=s.get("profile"), seed=s.get("seed"), **v)


# --- writing ------------------------------------------------------------------------------

def write(doc: dict, folder: Path, targets=TARGETS, base: Path | None = None) -> dict[str, Path]:
    """Write the chosen files into folder (atomically each); returns target -> path."""
    folder.mkdir(parents=True, exist_ok=True)
    made = {}
    for t in targets:
        if t == "json":
            text = json.dumps(micro_doc(doc, base), indent=2) + "\n"
        elif t == "yade":
            text = yade_script(doc, base)
        else:
            text = pfc2d_listing(doc, base)
        made[t] = write_atomic(folder / FILES[t], text)
    return made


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
    except (OSError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: not a readable report.json ({err})") from None
    if not isinstance(doc, dict) or "final" not in doc:
        raise InputError(f"{path}: not a report of slt calibrate (no 'final' set); an --analytic result "
                         "has no verified set to export")
    return doc
