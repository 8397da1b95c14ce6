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

from ..errors import InputError

TESTS = ("tension", "brazilian", "ucs", "shear", "biaxial")
PROFILES = ("smoke", "fast", "paper")
THICKNESS = 1.0  # m; the 2D model's unit thickness (PFC2D's t = 1)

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
# aspect = height / width of the specimen; 0 means "the test's own" (ASPECT below).
# elastic_only (0/1): UCS stops once E and nu are measured (first bond damage).
LOADING_DEFAULTS = {"confining": 0.0, "normal_stress": 0.0, "aspect": 0.0, "elastic_only": 0.0}
# Knobs of the integration, not of the material; they change the run, so they are in the spec.
#   dt_safety: fraction of the critical time step; rate_factor: multiplies the loading rate;
#   post_peak: stop once the stress fell to this fraction of its peak.
NUMERICS_DEFAULTS = {"dt_safety": 0.7, "rate_factor": 1.0, "post_peak": 0.7}

# Specimen width (m) per test and profile; height = width * aspect.  Brazilian: the disc
# diameter, carved from a square packing of that side.
WIDTHS = {
    "smoke": {"tension": 8e-3, "brazilian": 10e-3, "ucs": 10e-3, "shear": 10e-3, "biaxial": 8e-3},
    "fast": {"tension": 20e-3, "brazilian": 25e-3, "ucs": 25e-3, "shear": 25e-3, "biaxial": 20e-3},
    "paper": {"tension": 50e-3, "brazilian": 50e-3, "ucs": 50e-3, "shear": 50e-3, "biaxial": 50e-3},
}
ASPECT = {"tension": 2.0, "brazilian": 1.0, "ucs": 1.0, "shear": 1.0, "biaxial": 2.0}
MIN_DISKS = {"smoke": 200, "fast": 1500, "paper": 5000}

TRANSITS_TO_PEAK = 100.0  # P-wave transits before the estimated peak strain (quasi-static bound)
SAMPLES_TO_PEAK = 100     # rows of /series up to the estimated peak
STRAIN_LIMIT = 6.0        # stop at this multiple of the estimated peak strain, whatever happens
BOND_GAP = 0.0            # bond only touching pairs (genesis leaves overlaps: N >= 3.5 without a gap)
LOCKED_STRESS = 1e5       # Pa, locked-in isotropic stress of a bonded specimen (genesis.SIGMA0 if there)
K_E_ESTIMATE = 1.5        # table 9 (ratio 1.67): E ~ E_c * RR * K_E


def test_spec(kind: str, micro: dict | None = None, loading: dict | None = None,
              profile: str = "fast", seed: int = 1, numerics: dict | None = None) -> dict:
    """The normalized spec of one lab test; unknown keys are an error, not ignored."""
    if kind not in TESTS:
        raise InputError(f"unknown test {kind!r}; choose one of {', '.join(TESTS)}")
    if profile not in PROFILES:
        raise InputError(f"unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
    micro = dict(micro or {})
    loading = dict(loading or {})
    numerics = dict(numerics or {})
    for given, defaults, what in ((micro, MICRO_DEFAULTS, "micro-parameter"),
                                  (loading, LOADING_DEFAULTS, "loading parameter"),
                                  (numerics, NUMERICS_DEFAULTS, "numerics parameter")):
        unknown = sorted(set(given) - set(defaults))
        if unknown:
            raise InputError(f"unknown {what} {unknown[0]!r}; known: {', '.join(sorted(defaults))}")
    spec = {
        "kind": kind,
        "profile": profile,
        "seed": int(seed),
        "micro": {k: float(micro.get(k, v)) for k, v in MICRO_DEFAULTS.items()},
        "loading": {k: float(loading.get(k, v)) for k, v in LOADING_DEFAULTS.items()},
        "numerics": {k: float(numerics.get(k, v)) for k, v in NUMERICS_DEFAULTS.items()},
    }
    if spec["loading"]["aspect"] == 0.0:
        spec["loading"]["aspect"] = ASPECT[kind]
    _check(spec)
    spec["scene"] = scene_values(spec)
    return spec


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
    top = _genesis_value("MAX_POROSITY", 0.3)
    if not 0.1 <= m["porosity"] <= top:
        raise InputError(f"micro.porosity must be within [0.1, {top:g}] (frictionless genesis jams no looser), "
                         f"got {m['porosity']!r}")
    if not 0.0 <= m["damping"] < 1.0:
        raise InputError(f"micro.damping must be within [0, 1), got {m['damping']!r}")
    for name in ("confining", "normal_stress"):
        if ld[name] < 0:
            raise InputError(f"loading.{name} must be >= 0 (compression positive), got {ld[name]!r}")
    if spec["kind"] == "shear" and ld["normal_stress"] <= 0:
        pass  # a shear box at zero normal stress is legal (it gives the cohesion intercept)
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

def rr(micro: dict) -> float:
    """RR = 1/(1 + Rmax/Rmin) (the paper's shorthand)."""
    return 1.0 / (1.0 + micro["ratio"])


def disk_area(micro: dict) -> float:
    """Mean area of one disk (radii uniform in [Rmin, Rmax], as PFC draws them)."""
    a, b = micro["rmin"], micro["rmin"] * micro["ratio"]
    return math.pi * (a * a + a * b + b * b) / 3.0


def specimen_size(spec: dict) -> tuple[float, float]:
    """(width, height) of the specimen in m; for the Brazilian test the disc's diameter twice."""
    kind, micro = spec["kind"], spec["micro"]
    aspect = spec["loading"]["aspect"]
    width = WIDTHS[spec["profile"]][kind]
    per_disk = disk_area(micro) / (1.0 - micro["porosity"])
    # a disc holds pi/4 of its square packing
    usable = math.pi / 4.0 if kind == "brazilian" else 1.0
    need = math.sqrt(MIN_DISKS[spec["profile"]] * per_disk / (aspect * usable))
    width = max(width, need)
    # round to 0.1 mm so that packings of nearby sizes are shared, and keys read well
    width = math.ceil(width * 1e4) / 1e4
    return width, round(width * aspect, 6)


def packing_spec(spec: dict) -> dict:
    """The packing a test needs: what determines the specimen's geometry, nothing else.

    The genesis parameters (stiffness, stages, tolerances) belong to the packing helper's
    ``genesis.packing_spec``; without that module only the six geometric keys are given.
    """
    width, height = specimen_size(spec)
    m = spec["micro"]
    geometry = {"width": width, "height": height, "rmin": m["rmin"], "ratio": m["ratio"],
                "porosity": m["porosity"], "seed": int(spec["seed"])}
    try:
        from . import genesis
    except ImportError:
        return {"kind": "packing", **geometry}
    return genesis.packing_spec(**geometry)


def estimated_disks(spec: dict) -> int:
    width, height = specimen_size(spec)
    m = spec["micro"]
    n = width * height * (1 - m["porosity"]) / disk_area(m)
    return int(n * (math.pi / 4 if spec["kind"] == "brazilian" else 1))


# --- loading rate ---------------------------------------------------------------------------

def estimates(spec: dict) -> dict:
    """Rough macro values used only to set rates, sampling and limits (never reported).

    E from table 9 (K_E ~ 1.5); strengths from the paper's fits: tension K_D ~ 1.43 (table 4),
    Brazilian K_B ~ 0.8 (table 4), UCS min of the table-7 ends (1.55 sigma_cn, 1.76 tau_cs),
    shear c ~ 0.42 min(sigma_cn, tau_cs) (table 12) + 0.6 sigma_n.
    """
    m, ld = spec["micro"], spec["loading"]
    E = m["E_c"] * rr(m) * K_E_ESTIMATE
    fc = min(1.55 * m["sigma_cn"], 1.76 * m["tau_cs"])
    kind = spec["kind"]
    if kind == "tension":
        strength = m["sigma_cn"] * rr(m) * 1.43
    elif kind == "brazilian":
        strength = m["sigma_cn"] * rr(m) * 0.8
    elif kind == "ucs":
        strength = fc
    elif kind == "biaxial":
        strength = fc + 3.0 * ld["confining"]
    else:
        strength = 0.42 * min(m["sigma_cn"], m["tau_cs"]) + 0.6 * ld["normal_stress"]
    # a shear box deforms in shear (G ~ E / 2.5): its peak "strain" (displacement / width) is larger
    eps_peak = strength / E * (2.5 if kind == "shear" else 1.0)
    # Brazilian: the platen strain at failure is ~3x sigma_t / E (load concentrates at the platens)
    if kind == "brazilian":
        eps_peak *= 3.0
    return {"E": E, "strength": strength, "eps_peak": eps_peak}


def loading_rate(spec: dict) -> dict:
    """Strain rate (1/s) and platen speed (m/s) from the quasi-static criterion above."""
    width, height = specimen_size(spec)
    m = spec["micro"]
    est = estimates(spec)
    rho_bulk = m["density"] * (1.0 - m["porosity"])
    c = math.sqrt(est["E"] / rho_bulk)
    length = width if spec["kind"] == "shear" else height
    transit = length / c
    rate = est["eps_peak"] / (TRANSITS_TO_PEAK * transit) * spec["numerics"]["rate_factor"]
    return {"strain_rate": rate, "velocity": rate * length, "wave_speed": c, "transit_time": transit,
            "eps_peak_est": est["eps_peak"], "strength_est": est["strength"], "E_est": est["E"],
            "loaded_length": length}


# --- templates ------------------------------------------------------------------------------

def template_for(spec: dict) -> str:
    kind = spec["kind"]
    if kind == "packing":
        return "packing.py.j2"
    if kind not in TESTS:
        raise InputError(f"unknown test {kind!r}; choose one of {', '.join(TESTS)}")
    return f"{kind}.py.j2"


def context(spec: dict, output: str, packing_path: str | None, run_key: str, template_hash: str) -> dict:
    """Everything a test template reads; every value is baked into the rendered script."""
    from .spec import canonical_json

    if spec["kind"] == "packing":
        return {"spec_json": canonical_json(spec), "output": str(output), "run_key": run_key,
                "template_hash": template_hash}
    m, ld, nm = spec["micro"], spec["loading"], spec["numerics"]
    sc = spec.get("scene") or scene_values(spec)
    return {
        "spec": spec,
        "spec_json": canonical_json(spec),
        "kind": spec["kind"],
        "output": str(output),
        "packing_path": str(packing_path),
        "packing_key": spec.get("packing_key") or run_key_of_packing(spec),
        "run_key": run_key,
        "template_hash": template_hash,
        "seed": int(spec["seed"]),
        "micro": m,
        "thickness": THICKNESS,
        "confining": ld["confining"],
        "normal_stress": ld["normal_stress"],
        "elastic_only": bool(ld["elastic_only"]),
        "damping": m["damping"],
        "dt_safety": nm["dt_safety"],
        "post_peak": nm["post_peak"],
        **sc,
    }


def scene_values(spec: dict) -> dict:
    """The values derived from the spec by this module's rules (sizes, rate, limits, sampling).

    test_spec stores them in ``spec["scene"]``, so they are part of the run's key: changing a rule
    here (e.g. TRANSITS_TO_PEAK) makes new runs instead of reusing results made under the old rule.
    """
    width, height = specimen_size(spec)
    rate = loading_rate(spec)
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
        "bond_gap": _genesis_value("BOND_GAP", BOND_GAP),
        "locked_stress": _genesis_value("SIGMA0", LOCKED_STRESS),
        "grip": 2.0 * m["rmin"] * m["ratio"],   # tension grips: disks within one Rmax-diameter of an edge
        "strain_limit": STRAIN_LIMIT * rate["eps_peak_est"],
        "sample_time": time_to_peak / SAMPLES_TO_PEAK,
    }


def _genesis_value(name: str, default: float) -> float:
    try:
        from . import genesis
    except ImportError:
        return default
    return float(getattr(genesis, name, default))


def run_key_of_packing(spec: dict) -> str:
    """The packing's key, as the runner names its folder (a test's key depends on it, not on a path)."""
    from .spec import run_key
    from .templates import template_hash

    pspec = packing_spec(spec)
    try:
        th = template_hash(template_for(pspec))
    except Exception:  # packing template not there yet: key from the spec alone
        th = ""
    return run_key(pspec, th)
