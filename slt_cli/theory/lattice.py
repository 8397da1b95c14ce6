"""Closed-form elastic constants of the bonded hexagonal lattice (the `--packing hex` check).

Equal disks of radius R on a triangular lattice, every touching pair bonded with the CBM stiffnesses of
eqs. 3-5 as ``bond_contacts`` sets them: kn = E_c*A/L = E_c*T (A = 2RT, L = 2R), ks = kn/kk.  The affine
field is exact for this lattice (docs/cbm-on-yade.md, "Verification packing"), so the moduli are the
lattice sums:  K = (sqrt 3 / 2) kn/T,  G = (sqrt 3 / 4)(kn + ks)/T, and a specimen with free sides shows

    E = 2 sqrt(3) E_c (kk + 1) / (3 kk + 1),     nu = (kk - 1) / (3 kk + 1).
"""

from __future__ import annotations

import math

from ..errors import InputError

POROSITY = 1.0 - math.pi / (2.0 * math.sqrt(3.0))   # of the infinite lattice (0.0931)


def hex_elastic(E_c: float, kk: float) -> dict:
    """{'E', 'nu', 'K', 'G'} of the lattice (2D, per unit thickness; Pa for E_c in Pa)."""
    if not (E_c > 0 and math.isfinite(E_c)):
        raise InputError(f"E_c {E_c!r}: must be a positive number")
    if not (kk > 0 and math.isfinite(kk)):
        raise InputError(f"kk {kk!r}: the stiffness ratio kn/ks must be a positive number")
    kn, ks = E_c, E_c / kk          # per unit thickness (T = 1 m)
    bulk = math.sqrt(3.0) / 2.0 * kn
    shear = math.sqrt(3.0) / 4.0 * (kn + ks)
    return {"E": 4.0 * bulk * shear / (bulk + shear), "nu": (bulk - shear) / (bulk + shear),
            "K": bulk, "G": shear}
