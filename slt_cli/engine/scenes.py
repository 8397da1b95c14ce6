"""What each simulated lab test needs: its spec, its packing, its template context.

A *spec* is the normalized, JSON-able description of one run (SI units); its hash
is the run's identity, so every default is filled in here and nowhere else.

Profiles keep the particle radii (they are micro-parameters being calibrated) and
scale the specimen: ``paper`` has the paper's specimen sizes (section 2.2), ``fast``
half of them, ``smoke`` about a fifth (a few hundred disks).  A profile also never
lets a specimen hold fewer than ``MIN_DISKS`` disks: with Rmax/Rmin = 8 a 10 mm
square holds ~30 disks, so the specimen grows instead.

Loading rate (quasi-static criterion): the platen speed is chosen so that the
*estimated* peak strain is reached only after ``TRANSITS_TO_PEAK`` P-wave transit
times of the specimen (T_w = L / c, c = sqrt(E_est / rho_bulk)), i.e. the strain
added per wave transit is at most eps_peak_est / TRANSITS_TO_PEAK.  It depends on
the estimates only through E_est and the strength estimate, never on dt, so the
criterion holds the same for every profile.  ``numerics.rate_factor`` scales it
(the stability test halves it).
"""

from __future__ import annotations

import math

from .. import equations as eq
from ..errors import InputError
from . import genesis
from .kinds import KINDS, PROFILES, Registry
from .spec import canonical_json

# Table 3 of the paper (the plans' constants), SI.
MICRO_DEFAULTS = {
    "rmin": 0.2e-3,
    "ratio": 1.67,
    "sigma_cn": 20e6,
    "tau_cs": 50e6,
    "kk": 3.5,
    "E_c": 10e9,
    "mu": 1.7,
    "porosity": 0.16,
    "density": 2650.0,
    "damping": 0.7,
}
# aspect = height / width of the specimen; 0 means "the test's own" (its Kind's aspect).
# elastic_only (0/1): UCS stops once E and nu are measured (first bond damage).
LOADING_DEFAULTS = {"confining": 0.0, "normal_stress": 0.0, "aspect": 0.0, "elastic_only": 0.0}
# Knobs of the integration, not of the material; they change the run, so they are in the spec.
#   dt_safety: fraction of the critical time step; rate_factor: multiplies the loading rate;
#   post_peak: stop once the stress fell to this fraction of its peak.
NUMERICS_DEFAULTS = {"dt_safety": 0.7, "rate_factor": 1.0, "post_peak": 0.7}

# A specimen's width per test and profile and its aspect are the test kind's (engine/kinds.py).
MIN_DISKS = {"smoke": 200, "fast": 1500, "paper": 5000}
# Beyond this a specimen is a typo, not a test (rmin 2 µm: 3.7 million disks in the smoke UCS, weeks
# of one core); the paper's own specimens hold about 20 000.
MAX_DISKS = 1_000_000
SEED_MAX = 2**31 - 1  # a seed is a label; YADE's and HDF5's integers hold it, and seed + replicates

TRANSITS_TO_PEAK = 100.0  # P-wave transits before the estimated peak strain (quasi-static bound)
SAMPLES_TO_PEAK = 100     # rows of /series up to the estimated peak
STRAIN_LIMIT = 6.0        # stop at this multiple of the estimated peak strain, whatever happens
# micro["bond_range"] (gamma): bond every pair with gap <= gamma (R1 + R2) (docs/cbm-on-yade.md, bond range).
# A micro-parameter the calibration moves; kept in the spec only when > 0, so runs made at gamma 0 keep
# their keys.  It becomes the scene's bond_gap, which is part of every run's key.
# Micro-parameters beyond table 3's, each kept in the spec only when it differs from its default (so the
# runs made before it existed keep their keys); MICRO_NAMES is every micro-parameter a spec can hold.
MICRO_OPTIONAL = {"bond_range": 0.0, "cluster_size": 0.0, "cluster_strength": 1.0,
                  "rolling_stiffness": 0.0, "rolling_friction": 0.0}
# grain clusters (docs/strength-ratio.md): mean disks per cluster (0 off, else 2-100), inner bond strength factor
CLUSTER_SIZE_RANGE = (2.0, 100.0)
CLUSTER_STRENGTH_RANGE = (1.0, 1000.0)
# moment-carrying bonds (docs/cbm-on-yade.md): YADE's alphaKr (kr = alphaKr ks R1 R2; 0: no contact moments)
# and etaRoll (an unbonded contact's rolling moment at most etaRoll min(R1, R2) Fn; 0: it rolls freely)
ROLLING_STIFFNESS_MAX = 100.0
ROLLING_FRICTION_MAX = 10.0
MICRO_NAMES = (*MICRO_DEFAULTS, *MICRO_OPTIONAL)
K_E_ESTIMATE = 1.5        # table 9 (ratio 1.67): E ~ E_c * RR * K_E
# Options of a run beside micro, loading and numerics (strings or numbers; CLI: --packing,
# --brazilian-loading, --platen-friction). A spec holds an option only when it differs from its default,
# so the runs made before the option existed keep their keys.
#   packing: "random" (the genesis of packing.py.j2) or "hex", the verification lattice of equal disks
#     (docs/cbm-on-yade.md, "Verification packing");
#   brazilian_loading: "jaws" (clamped arcs of disks at the poles) or "walls" (two flat walls, PFC's);
#   platen_friction: friction coefficient of the loading platens / walls (ucs, biaxial, Brazilian walls);
#   genesis_friction: disk friction while the random packing grows (0: the frictionless genesis). A
#     candidate cause of fc's difference from PFC2D (issue 12): other contact fabrics at the same porosity.
OPTIONS = {"packing": "random", "brazilian_loading": "jaws", "platen_friction": 0.0,
           "genesis_friction": 0.0}
OPTION_CHOICES = {"packing": ("random", "hex"), "brazilian_loading": ("jaws", "walls")}
OPTION_TESTS = {"packing": ("ucs", "tension", "biaxial"), "brazilian_loading": ("brazilian",),
                "platen_friction": ("ucs", "biaxial", "brazilian"),
                "genesis_friction": ("ucs", "tension", "biaxial", "brazilian", "shear")}
PACKINGS = OPTION_CHOICES["packing"]


def test_spec(kind: str, micro: dict | None = None, loading: dict | None = None,
              profile: str = "fast", seed: int = 1, numerics: dict | None = None, kinds=KINDS,
              **options) -> dict:
    """The normalized spec of one lab test; unknown keys are an error, not ignored.

    ``options``: the run options of OPTIONS (e.g. ``packing="hex"``)."""
    test = kinds[kind]  # InputError for an unknown test
    if profile not in PROFILES:
        raise InputError(f"unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
    micro = dict(micro or {})
    optional = {k: float(micro.pop(k, v)) for k, v in MICRO_OPTIONAL.items()}
    loading = dict(loading or {})
    numerics = dict(numerics or {})
    for given, defaults, what in ((micro, MICRO_DEFAULTS, "micro-parameter"),
                                  (loading, LOADING_DEFAULTS, "loading parameter"),
                                  (numerics, NUMERICS_DEFAULTS, "numerics parameter")):
        unknown = sorted(set(given) - set(defaults))
        if unknown:
            known = MICRO_NAMES if given is micro else defaults
            raise InputError(f"unknown {what} {unknown[0]!r}; known: {', '.join(sorted(known))}")
    options = _options(kind, options)
    if options.get("packing", "random") != "random":
        micro = _hex_micro(micro)
    spec = {
        "kind": kind,
        "profile": profile,
        "seed": int(seed),
        "micro": {k: float(micro.get(k, v)) for k, v in MICRO_DEFAULTS.items()},
        "loading": {k: float(loading.get(k, v)) for k, v in LOADING_DEFAULTS.items()},
        "numerics": {k: float(numerics.get(k, v)) for k, v in NUMERICS_DEFAULTS.items()},
    }
    if not 0.0 <= optional["bond_range"] <= eq.BOND_RANGE_MAX:
        raise InputError(f"micro.bond_range must be within [0, {eq.BOND_RANGE_MAX:g}], "
                         f"got {optional['bond_range']!r}")
    size, strength = optional["cluster_size"], optional["cluster_strength"]
    if not (size == 0 or CLUSTER_SIZE_RANGE[0] <= size <= CLUSTER_SIZE_RANGE[1]):
        raise InputError(f"micro.cluster_size must be 0 (no clusters) or within [{CLUSTER_SIZE_RANGE[0]:g}, "
                         f"{CLUSTER_SIZE_RANGE[1]:g}] disks, got {size!r}")
    if not CLUSTER_STRENGTH_RANGE[0] <= strength <= CLUSTER_STRENGTH_RANGE[1]:
        raise InputError(f"micro.cluster_strength must be within [{CLUSTER_STRENGTH_RANGE[0]:g}, "
                         f"{CLUSTER_STRENGTH_RANGE[1]:g}], got {strength!r}")
    if size == 0:
        optional["cluster_strength"] = 1.0  # no clusters: the factor means nothing and stays out of the key
    _check_moments(optional["rolling_stiffness"], optional["rolling_friction"])
    spec["micro"].update({k: v for k, v in optional.items() if v != MICRO_OPTIONAL[k]})
    if spec["loading"]["aspect"] == 0.0:
        spec["loading"]["aspect"] = test.aspect
    spec.update(options)
    _check(spec)
    if not 0 <= spec["seed"] <= SEED_MAX:
        raise InputError(f"seed must be within [0, {SEED_MAX}], got {spec['seed']}")
    disks = estimated_disks(spec, kinds)
    if disks > MAX_DISKS:
        raise InputError(f"micro.rmin {spec['micro']['rmin'] * 1e3:g} mm: the {profile} {kind} specimen would "
                         f"hold about {disks:,} disks (at most {MAX_DISKS:,}); use a larger Rmin or a smaller "
                         "profile")
    spec["scene"] = scene_values(spec, kinds)
    return spec


def _check_moments(stiffness: float, friction: float) -> None:
    """The moment lever's ranges; a rolling friction needs the rolling stiffness (without it no contact
    carries a moment, so the friction would change nothing but the run's key)."""
    for name, value, top in (("rolling_stiffness", stiffness, ROLLING_STIFFNESS_MAX),
                             ("rolling_friction", friction, ROLLING_FRICTION_MAX)):
        if not 0.0 <= value <= top:
            raise InputError(f"micro.{name} must be within [0, {top:g}], got {value!r}")
    if friction > 0 and stiffness == 0:
        raise InputError(f"micro.rolling_friction {friction:g} needs a rolling_stiffness > 0: without one no "
                         "contact carries a moment")


def micro_values(micro: dict) -> dict:
    """Every micro-parameter (MICRO_NAMES) of a spec's ``micro``, the optional ones at their defaults."""
    return {k: float(micro[k]) if k in micro else MICRO_OPTIONAL[k] for k in MICRO_NAMES}


def _options(kind: str, given: dict) -> dict:
    """The options that differ from their defaults, checked (an option names its CLI flag)."""
    out = {}
    for name, value in given.items():
        flag = "--" + name.replace("_", "-")
        if name not in OPTIONS:
            raise InputError(f"unknown option {name!r}; known: {', '.join(OPTIONS)}")
        if name in OPTION_CHOICES and value not in OPTION_CHOICES[name]:
            raise InputError(f"{flag} {value!r}: choose one of {', '.join(OPTION_CHOICES[name])}")
        if name not in OPTION_CHOICES:
            value = float(value)
            if not (math.isfinite(value) and value >= 0):
                raise InputError(f"{flag} must be a number >= 0, got {value!r}")
        if value == OPTIONS[name]:
            continue
        if kind not in OPTION_TESTS[name]:
            raise InputError(f"{flag} {value} is for {', '.join(OPTION_TESTS[name])}, not {kind}")
        out[name] = value
    if kind == "brazilian" and "platen_friction" in out and out.get("brazilian_loading", OPTIONS[
            "brazilian_loading"]) != "walls":
        raise InputError("--platen-friction on a Brazilian test needs --brazilian-loading walls")
    return out


def option(spec: dict, name: str):
    """A run option's value (its default when the spec does not hold it)."""
    return spec.get(name, OPTIONS[name])


def _hex_micro(micro: dict) -> dict:
    """The lattice fixes Rmax/Rmin (1) and the porosity (the lattice's): say so if they were given."""
    from ..theory.lattice import POROSITY

    for name, value in (("ratio", 1.0), ("porosity", POROSITY)):
        if name in micro and abs(micro[name] - value) > 1e-9:
            raise InputError(f"--packing hex: micro.{name} is fixed by the lattice ({value:.4g}), "
                             f"got {micro[name]!r}")
    return {**micro, "ratio": 1.0, "porosity": round(POROSITY, 6)}


def _check(spec: dict) -> None:
    """Ranges a simulation can run with; a bad value names its field."""
    m, ld, nm = spec["micro"], spec["loading"], spec["numerics"]
    positive = ("rmin", "sigma_cn", "tau_cs", "kk", "E_c", "density")
    for name in positive:
        if not (m[name] > 0 and math.isfinite(m[name])):
            raise InputError(f"micro.{name} must be a positive number, got {m[name]!r}")
    if not m["ratio"] >= 1.0:
        raise InputError(f"micro.ratio (Rmax/Rmin) must be >= 1, got {m['ratio']!r}")
    if not m["mu"] >= 0.0:
        raise InputError(f"micro.mu must be >= 0, got {m['mu']!r}")
    top = genesis.MAX_POROSITY
    if option(spec, "packing") == "random" and not 0.1 <= m["porosity"] <= top:
        raise InputError(f"micro.porosity must be within [0.1, {top:g}] (frictionless genesis jams no looser), "
                         f"got {m['porosity']!r}")
    if not 0.0 <= m["damping"] < 1.0:
        raise InputError(f"micro.damping must be within [0, 1), got {m['damping']!r}")
    for name in ("confining", "normal_stress"):
        if ld[name] < 0:
            raise InputError(f"loading.{name} must be >= 0 (compression positive), got {ld[name]!r}")
    if not 0.25 <= ld["aspect"] <= 4:
        raise InputError(f"loading.aspect (height/width) must be within [0.25, 4], got {ld['aspect']!r}")
    if ld["elastic_only"] not in (0.0, 1.0):
        raise InputError(f"loading.elastic_only must be 0 or 1, got {ld['elastic_only']!r}")
    if not nm["dt_safety"] > 0:
        raise InputError(f"numerics.dt_safety must be > 0, got {nm['dt_safety']!r}")
    if not nm["rate_factor"] > 0:
        raise InputError(f"numerics.rate_factor must be > 0, got {nm['rate_factor']!r}")
    if not 0 < nm["post_peak"] < 1:
        raise InputError(f"numerics.post_peak must be within (0, 1), got {nm['post_peak']!r}")


# --- geometry -------------------------------------------------------------------------------

def specimen_size(spec: dict, kinds=KINDS) -> tuple[float, float]:
    """(width, height) of the specimen in m; for the Brazilian test the disc's diameter twice."""
    test, micro = kinds[spec["kind"]], spec["micro"]
    aspect = spec["loading"]["aspect"]
    width = test.widths[spec["profile"]]
    per_disk = eq.mean_disk_area(micro["rmin"], micro["ratio"]) / (1.0 - micro["porosity"])
    usable = test.usable_fraction
    need = math.sqrt(MIN_DISKS[spec["profile"]] * per_disk / (aspect * usable))
    width = max(width, need)
    # round to 0.1 mm so that packings of nearby sizes are shared, and keys read well
    width = math.ceil(width * 1e4) / 1e4
    return width, round(width * aspect, 6)


def packing_spec(spec: dict, kinds=KINDS) -> dict:
    """The packing a test needs: what determines the specimen's geometry, nothing else (the genesis
    parameters are ``genesis.packing_spec``'s)."""
    width, height = specimen_size(spec, kinds)
    m = spec["micro"]
    lattice = None if option(spec, "packing") == "random" else option(spec, "packing")
    return genesis.packing_spec(width=width, height=height, rmin=m["rmin"], ratio=m["ratio"],
                                porosity=m["porosity"], seed=int(spec["seed"]), lattice=lattice,
                                genesis_friction=option(spec, "genesis_friction"))


def estimated_disks(spec: dict, kinds=KINDS) -> int:
    width, height = specimen_size(spec, kinds)
    m = spec["micro"]
    n = width * height * (1 - m["porosity"]) / eq.mean_disk_area(m["rmin"], m["ratio"])
    return int(n * kinds[spec["kind"]].usable_fraction)


# --- loading rate ---------------------------------------------------------------------------

def estimates(spec: dict, kinds=KINDS) -> dict:
    """Rough macro values used only to set rates, sampling and limits (never reported): E from
    table 9 (K_E ~ 1.5; a hex lattice's own closed form), the strength and the peak strain from the
    test kind's estimate."""
    m, test = spec["micro"], kinds[spec["kind"]]
    E = eq.e_line(m["E_c"], eq.rr(m["ratio"]), K_E_ESTIMATE)
    if option(spec, "packing") == "hex":
        from ..theory.lattice import hex_elastic
        E = hex_elastic(m["E_c"], m["kk"])["E"]
    strength = test.strength(m, spec["loading"])
    return {"E": E, "strength": strength, "eps_peak": strength / E * test.peak_strain_factor}


def loading_rate(spec: dict, kinds=KINDS) -> dict:
    """Strain rate (1/s) and platen speed (m/s) from the quasi-static criterion above."""
    width, height = specimen_size(spec, kinds)
    m = spec["micro"]
    est = estimates(spec, kinds)
    rho_bulk = m["density"] * (1.0 - m["porosity"])
    c = math.sqrt(est["E"] / rho_bulk)
    length = width if kinds[spec["kind"]].loads_width else height
    transit = length / c
    rate = est["eps_peak"] / (TRANSITS_TO_PEAK * transit) * spec["numerics"]["rate_factor"]
    return {"strain_rate": rate, "velocity": rate * length, "wave_speed": c, "transit_time": transit,
            "eps_peak_est": est["eps_peak"], "strength_est": est["strength"], "E_est": est["E"],
            "loaded_length": length}


# --- templates ------------------------------------------------------------------------------

def context(spec: dict, output: str, packing_path: str | None, run_key: str, template_hash: str,
            kinds=KINDS) -> dict:
    """Everything a test template reads; every value is baked into the rendered script.
    The model's constants come from ``equations`` (thickness, bond gap, locked-in stress).
    A test's spec is a planned one: ``identity.plan_run`` gave it its packing's ``packing_key``."""
    if spec["kind"] == "packing":
        return {"spec_json": canonical_json(spec), "output": str(output), "run_key": run_key,
                "template_hash": template_hash, "thickness": eq.THICKNESS}
    m, ld, nm = spec["micro"], spec["loading"], spec["numerics"]
    sc = spec.get("scene") or scene_values(spec, kinds)
    return {
        "spec_json": canonical_json(spec),
        "kind": spec["kind"],
        "output": str(output),
        "packing_path": str(packing_path),
        "packing_key": spec["packing_key"],
        "run_key": run_key,
        "template_hash": template_hash,
        "seed": int(spec["seed"]),
        "thickness": eq.THICKNESS,
        "confining": ld["confining"],
        "normal_stress": ld["normal_stress"],
        "elastic_only": bool(ld["elastic_only"]),
        "damping": m["damping"],
        "dt_safety": nm["dt_safety"],
        "cluster_size": m.get("cluster_size", 0.0),
        "cluster_strength": m.get("cluster_strength", 1.0),
        "rolling_stiffness": m.get("rolling_stiffness", 0.0),
        "rolling_friction": m.get("rolling_friction", 0.0),
        "post_peak": nm["post_peak"],
        **{name: option(spec, name) for name in OPTIONS},
        **sc,
    }


def scene_values(spec: dict, kinds=KINDS) -> dict:
    """The values derived from the spec by this module's rules (sizes, rate, limits, sampling).

    test_spec stores them in ``spec["scene"]``, so they are part of the run's key: changing a rule
    here (e.g. TRANSITS_TO_PEAK) makes new runs instead of reusing results made under the old rule.
    """
    width, height = specimen_size(spec, kinds)
    rate = loading_rate(spec, kinds)
    m = spec["micro"]
    time_to_peak = rate["eps_peak_est"] / rate["strain_rate"]  # s of simulated time to the estimated peak
    return {
        "width": width,
        "height": height,
        "strain_rate": rate["strain_rate"],
        "velocity": rate["velocity"],
        "eps_peak_est": rate["eps_peak_est"],
        "strength_est": rate["strength_est"],
        "E_est": rate["E_est"],
        "wave_speed": rate["wave_speed"],
        "transit_time": rate["transit_time"],
        "transits_to_peak": TRANSITS_TO_PEAK,
        "bond_gap": m.get("bond_range", eq.BOND_GAP),
        "locked_stress": eq.LOCKED_STRESS,
        "grip": 2.0 * m["rmin"] * m["ratio"],   # tension grips: disks within one Rmax-diameter of an edge
        "strain_limit": STRAIN_LIMIT * rate["eps_peak_est"],
        "sample_time": time_to_peak / SAMPLES_TO_PEAK,
    }


# --- the runner's registry ------------------------------------------------------------------

class Scenes(Registry):
    """The test kinds with the three calls the runner makes for a spec: its packing, its template
    and its context, by this module's rules.  Tests hand the runner another object with these three
    calls (tests/fake_yade/scene.py)."""

    def packing_spec(self, spec: dict) -> dict | None:
        return packing_spec(spec, self)

    def template_for(self, spec: dict) -> str:
        return genesis.TEMPLATE if spec["kind"] == "packing" else self[spec["kind"]].template

    def context(self, spec: dict, output: str, packing_path, run_key: str, template_hash: str) -> dict:
        return context(spec, output=output, packing_path=packing_path, run_key=run_key,
                       template_hash=template_hash, kinds=self)


SCENES = Scenes(KINDS)  # the registry the runner, the executor and the commands use
