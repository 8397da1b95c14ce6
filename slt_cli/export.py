"""Take a calibration away: the final set as ``micro.json``, as a YADE script, as a PFC2D listing.

``report_files(doc, folder)`` is the one hook ``slt calibrate`` calls when it writes its report; ``slt
export REPORT.json`` calls ``write`` on any report.  Three files (docs/export.md):

- ``micro.json``: the final set in SI, every value with its unit, the engine (YADE) version, the
  specimen the set was verified on and what it gave;
- ``final_set_yade.py``: the final set's UCS script exactly as slt ran it, with the packing's disks
  embedded instead of a path, writing beside itself, and printing fc and E measured as the report
  measures them (``engine/series.py``'s functions, copied in): Debian's ``/usr/bin/python3.11`` with
  YADE's py folder on PYTHONPATH runs it, no slt needed;
- ``final_set_pfc2d.txt``: the set as PFC2D (6.0 and later) linear contact bond commands, with the
  CBM <-> YADE mapping.  PFC is commercial: the listing is written from its documentation, not tested.
"""

from __future__ import annotations

import ast
import inspect
import json
import re
from pathlib import Path

from . import __version__
from .errors import InputError
from .files import write_atomic

FILES = {"json": "micro.json", "yade": "final_set_yade.py", "pfc2d": "final_set_pfc2d.txt"}
TARGETS = tuple(FILES)
UCS_OUTPUT = "final_set_ucs.h5"  # what final_set_yade.py writes, beside itself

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


def seed_values(doc: dict) -> dict:
    """The final set's simulated values on the report's first seed (the run exported), not the mean over
    the seeds the report judges the tolerance on."""
    fin = final(doc)
    own = fin.get("by_seed", {}).get(str(doc.get("settings", {}).get("seed")))
    return {k: v for k, v in (own or fin.get("simulated", {})).items() if k in MACRO_UNITS}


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


def final_ucs_run(doc: dict, base: Path | None = None) -> Path | None:
    """result.h5 of the final set's UCS run, or None when the report does not point at one that exists."""
    name, seed = final(doc).get("set"), doc.get("settings", {}).get("seed")
    for rec in doc.get("runs", []):
        ucs = rec.get("test", rec.get("kind")) == "ucs" or (rec.get("kind") == "ucs" and rec.get("seed") == seed)
        if rec.get("set") == name and ucs and rec.get("status") == "ok":
            return _resolve(rec.get("path"), base, doc)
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
        "parameters": {k: {"value": float(values[k]), "unit": u, "meaning": m} for k, (u, m) in PARAMETERS.items()},
        "simulated": {k: {"value": float(v), "unit": MACRO_UNITS.get(k, "")}
                      for k, v in seed_values(doc).items() if v is not None},
        "ucs_specimen": {k: specimen[k] for k in ("width", "height", "n_disks", "n_bonds", "porosity",
                                                  "coordination") if k in specimen},
        "notes": "SI units. A = 2 min(R1, R2) t, L = R1 + R2. The simulated values are the final set's runs "
                 "at this profile and seed; another packing (seed) or specimen size scatters them.",
    }


# --- final_set_yade.py --------------------------------------------------------------------

HEADER = '''\
# final_set_yade.py -- written by slt {version} (slt export): the calibrated set of "{rock}" ({set},
# profile {profile}, seed {seed}) as a UCS test on YADE, with the packing's {n} disks embedded.
# Rerun by hand (no slt needed; YADE from Debian):
#   OMP_NUM_THREADS=1 PYTHONPATH=/usr/lib/x86_64-linux-gnu/yade-double/py /usr/bin/python3.11 final_set_yade.py
# It writes {output} beside itself and prints fc and E next to the report's
# (fc {fc_mpa:.3f} MPa, E {e_gpa:.3f} GPa).  Below: the script slt ran for the report, unchanged but for
# the packing (embedded) and the output path.
'''

PACKING_WRITER = '''\
# ---- the packing, embedded by slt export (the genesis' disks and attributes, SI) ----
EMBEDDED_PACKING = {packing}


def _embedded_packing_file():
    """Write the embedded packing as the packing.h5 the script reads (a temporary file)."""
    import atexit
    import shutil
    import tempfile
    folder = tempfile.mkdtemp(prefix="slt-packing-")
    atexit.register(shutil.rmtree, folder, True)
    path = os.path.join(folder, "packing.h5")
    with h5py.File(path, "w") as f:
        for k in ("x", "y", "r"):
            f.create_dataset("disks/" + k, data=np.asarray(EMBEDDED_PACKING[k], dtype="f8"))
        for k, v in EMBEDDED_PACKING["attrs"].items():
            f.attrs[k] = v
    return path


PACKING = _embedded_packing_file()
OUTPUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), {output!r})
'''

MEASURE = '''

# ---- slt export: fc and E measured as the report measures them (slt_cli/engine/series.py) ----
E_WINDOW = {window!r}
REPORT = {report!r}


{functions}

def _print_fc_and_e():
    with h5py.File(OUTPUT, "r") as f:
        status = f.attrs["status"]
        s = {{k: np.asarray(f["series/" + k][...]) for k in
             ("axial_stress", "axial_strain", "lateral_strain", "axial_strain_bulk")}}
    if status != "ok":
        print("final set UCS: the run did not finish ok (see above)")
        sys.exit(1)
    fc = float(np.max(s["axial_stress"]))
    m = elastic_window(s["axial_stress"], s["axial_strain"], s["lateral_strain"], s["axial_strain_bulk"])
    print("final set UCS: fc %.3f MPa (report %.3f, %+.2f%%), E %.3f GPa (report %.3f, %+.2f%%), nu %.3f"
          % (fc / 1e6, REPORT["fc"] / 1e6, 100 * (fc / REPORT["fc"] - 1), m["E"] / 1e9, REPORT["E"] / 1e9,
             100 * (m["E"] / REPORT["E"] - 1), m["nu"]))


_print_fc_and_e()
'''


def _packing_literal(path: Path) -> tuple[str, int]:
    """The packing file as a Python literal (repr floats: the round trip is exact)."""
    import h5py
    with h5py.File(path, "r") as f:
        disks = {k: [float(v) for v in f["disks/" + k][...]] for k in ("x", "y", "r")}
        attrs = _plain(f.attrs)
    lines = ["{"]
    for k, vals in disks.items():
        lines.append(f"    {k!r}: [")
        for i in range(0, len(vals), 4):
            lines.append("        " + ", ".join(repr(v) for v in vals[i:i + 4]) + ",")
        lines.append("    ],")
    lines.append(f"    'attrs': {attrs!r},")
    lines.append("}")
    return "\n".join(lines), len(disks["x"])


def _assigned(text: str, name: str) -> re.Match:
    found = list(re.finditer(rf"^{name} = (.*)$", text, flags=re.M))
    if len(found) != 1:
        raise InputError(f"the final set's UCS script has {len(found)} '{name} = ' lines (expected 1): "
                         "it was not rendered by this slt; rerun slt calibrate")
    return found[0]


def yade_script(doc: dict, base: Path | None = None) -> str:
    from .engine import series

    fin = final(doc)
    result = final_ucs_run(doc, base)
    if result is None or not (result.parent / "script.py").is_file():
        raise InputError("the final set's UCS run (result.h5 and script.py) is not where the report says; "
                         "rerun slt calibrate with the same --out to make it again")
    text = (result.parent / "script.py").read_text(encoding="utf-8")
    packing = Path(ast.literal_eval(_assigned(text, "PACKING").group(1)))
    if not packing.is_file():
        raise InputError(f"the final set's packing {packing} is gone; rerun slt calibrate with the same --out")
    literal, n = _packing_literal(packing)
    sim = seed_values(doc)
    if "fc" not in sim or "E" not in sim:
        raise InputError("the final set has no simulated fc and E to reproduce")
    # OUTPUT comes before PACKING in the header; both are replaced by the block at PACKING's place
    out = _assigned(text, "OUTPUT")
    text = text[:out.start()] + text[out.end() + 1:]
    pk = _assigned(text, "PACKING")
    block = PACKING_WRITER.format(packing=literal, output=UCS_OUTPUT)
    text = text[:pk.start()] + block + text[pk.end() + 1:]
    text = "\n".join(line for line in text.splitlines() if not line.startswith("# slt-output:")) + "\n"
    s = doc.get("settings", {})
    head = HEADER.format(version=__version__, rock=doc.get("name"), set=fin.get("set"),
                         profile=s.get("profile"), seed=s.get("seed"), n=n, output=UCS_OUTPUT,
                         fc_mpa=sim["fc"] / 1e6, e_gpa=sim["E"] / 1e9)
    functions = "\n\n".join(inspect.getsource(f) for f in (series._crossing, series._at, series.elastic_window))
    tail = MEASURE.format(window=tuple(series.E_WINDOW), report={"fc": sim["fc"], "E": sim["E"]},
                          functions=functions)
    return head + text + tail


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
