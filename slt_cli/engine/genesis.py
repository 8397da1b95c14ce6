"""Specimen genesis: the packing spec (every default filled in here) and the packing template context.

A packing is its own run (``DIR/packings/<key>/packing.h5``), keyed like a test run; tests hold the
packing's key. ``yade_templates/packing.py.j2`` reads every parameter from the spec, so the rendered
script reruns by hand. See docs/cbm-on-yade.md for the procedure and its measured cost.
"""

from __future__ import annotations

from .. import equations as eq
from ..errors import InputError

TEMPLATE = "packing.py.j2"

# Genesis controls (not material properties). E_gen only scales the genesis stress: the geometry of a
# packing past jamming at a given porosity is set by the overlaps, not by the stiffness.
GENESIS_DEFAULTS = {
    "porosity": 0.16,
    "E_gen": 1e8,        # genesis contact kn = E_gen * 1 m
    "density": 2650.0,
    "shrink": 0.5,       # radii at placement / drawn radii
    "damping_grow": 0.3,
    "damping": 0.8,
    "grow_stages": 10,
    "grow_steps": 200,
    "settle_steps": 100,
    "unb_tol": 0.03,     # mean unbalanced force ratio that ends settling
    "max_steps": 200000,
}
MAX_POROSITY = 0.18
LATTICES = ("hex",)  # "lattice": "hex" makes packing.py.j2 lay a hexagonal lattice of equal disks


def packing_spec(width: float, height: float, rmin: float, ratio: float, seed: int = 1,
                 lattice: str | None = None, genesis_friction: float = 0.0, **overrides) -> dict:
    """The normalized spec of one packing (SI); unknown keys are an error.

    ``lattice="hex"``: the verification lattice (equal disks, ratio 1; its porosity is the lattice's).
    A random packing's spec has no ``lattice`` key, so its key is what it was before lattices existed.
    ``genesis_friction``: the disks' friction while they grow (0, the default, is not held in the spec).
    """
    if lattice is not None:
        if genesis_friction:
            raise InputError("--genesis-friction is for the random packing, not a lattice")
        return _lattice_spec(width, height, rmin, ratio, seed, lattice, overrides)
    unknown = sorted(set(overrides) - set(GENESIS_DEFAULTS))
    if unknown:
        raise InputError(f"unknown genesis parameter {unknown[0]!r}; known: "
                         f"{', '.join(sorted(GENESIS_DEFAULTS))}")
    if not (width > 0 and height > 0):
        raise InputError(f"packing size {width} x {height} m: both must be positive")
    if not rmin > 0:
        raise InputError(f"rmin {rmin} m must be positive")
    if not ratio >= 1.0:
        raise InputError(f"ratio Rmax/Rmin {ratio} must be >= 1")
    if 2 * rmin * ratio > min(width, height) / 4:
        raise InputError(f"disks of radius up to {rmin * ratio:g} m are too big for a "
                         f"{width:g} x {height:g} m specimen; use a bigger specimen or smaller rmin")
    spec = {"kind": "packing", "width": float(width), "height": float(height),
            "rmin": float(rmin), "ratio": float(ratio), "seed": int(seed)}
    for k, v in GENESIS_DEFAULTS.items():
        spec[k] = type(v)(overrides.get(k, v))
    if genesis_friction:
        spec["genesis_friction"] = float(genesis_friction)
    # Frictionless disks (radii ratio ~1.67) jam at n ~ 0.18-0.19 in a walled box: a looser target
    # leaves a gas of disks with no contacts (measured: n = 0.20 -> coordination 0.02).
    if not 0.1 <= spec["porosity"] <= MAX_POROSITY:
        raise InputError(f"porosity {spec['porosity']} outside 0.1-{MAX_POROSITY}: frictionless genesis "
                         f"jams denser than n ~ 0.18 (n = 0.18 gave coordination 3.5)")
    return spec


def _lattice_spec(width, height, rmin, ratio, seed, lattice, overrides) -> dict:
    from ..theory.lattice import POROSITY

    if lattice not in LATTICES:
        raise InputError(f"unknown lattice {lattice!r}; known: {', '.join(LATTICES)}")
    if abs(ratio - 1.0) > 1e-9:
        raise InputError(f"a {lattice} lattice has equal disks: ratio Rmax/Rmin must be 1, got {ratio}")
    if not (width > 0 and height > 0 and rmin > 0 and 4 * rmin <= min(width, height) / 4):
        raise InputError(f"a {width:g} x {height:g} m lattice of radius {rmin:g} m: sizes must be positive "
                         f"and hold at least 4 disks across")
    spec = {"kind": "packing", "lattice": lattice, "width": float(width), "height": float(height),
            "rmin": float(rmin), "ratio": 1.0, "seed": int(seed)}
    # the random genesis' keys too (unused by the lattice), so the template reads one set of constants
    for k, v in GENESIS_DEFAULTS.items():
        spec[k] = type(v)(overrides.get(k, v))
    spec["porosity"] = round(POROSITY, 6)
    return spec


def estimate_disks(width: float, height: float, rmin: float, ratio: float,
                   porosity: float = GENESIS_DEFAULTS["porosity"]) -> int:
    """Expected disk count: solid area over the mean disk area of radii uniform in [rmin, ratio*rmin]."""
    return int(round((1.0 - porosity) * width * height / eq.mean_disk_area(rmin, ratio)))


