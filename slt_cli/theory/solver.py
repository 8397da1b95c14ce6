"""Linear solver of the representative unit (unit 5, figs. 2-7): eqs. 1, 2 and 4 as one linear system.

Geometry (our reading of section 1.1-1.2, checked against eqs. 6, 7, 15 and table 1)
------------------------------------------------------------------------------------
Four disks, no rotations (the paper's unit has none): two large disks O_A (top) and O_C (bottom) on a
vertical line, two small disks O_D (left, held fixed) and O_B (right); L = R1 + R2 = Rmin + Rmax.
With the origin at the middle of O_A-O_C::

    O_A = (0,  L sin θ)      O_B = ( L cos θ, 0)
    O_C = (0, -L sin θ)      O_D = (-L cos θ, 0)

Contacts (first -> second disk, unit normal n pointing from first to second; the shear direction
t is n turned 90° clockwise, which is the paper's "clockwise positive" shear)::

    C1: D -> A   n = (cos θ,  sin θ)
    C2: A -> B   n = (cos θ, -sin θ)
    C3: C -> B   n = (cos θ,  sin θ)
    C4: D -> C   n = (cos θ, -sin θ)
    C5: C -> A   n = (0, 1)            (large-large, length 2 Rmax = 2 L sin θ)

so sin θ = Rmax / (Rmin + Rmax) = 1 - RR for unit 5 itself; the closed forms keep θ and RR apart and
so does this solver.  Displacements: O_A = (Δ1, Δ2), O_B = (Δ3, Δ4), O_C = (Δ5, Δ6), O_D = 0.
Contact laws (eq. 4): f_n = k_n Δ_n (tension positive), f_s = k_s Δ_s, with
Δ_n = (u_second - u_first)·n and Δ_s = (u_second - u_first)·t.  This reproduces eq. 1 as printed and
eq. 2 after two extraction garbles (line 3 reads Δ5 for Δ3, line 9 reads Δ_s5 for Δ_n5); see
docs/paper-errata.md.

The unit is one periodic cell of 2 L cos θ by 2 L sin θ (O_A-O_C and O_B-O_D are one period apart),
hence σ_y = F / (2 L cos θ), σ_x = F / (2 L sin θ), ε_y = (Δ2 - Δ6) / (2 L sin θ),
ε_x = Δ3 / (2 L cos θ); unit thickness t = 1.

Load cases (external forces on O_A, O_B, O_C; O_D takes the reaction)
--------------------------------------------------------------------
``tension_y``: +F·ŷ on O_A, -F·ŷ on O_C.   ``tension_x``: +F·x̂ on O_B.
``compression_y`` / ``compression_x``: the same with -F.
``shear``: +F·x̂ on O_A, -F·x̂ on O_C and +F tan θ·ŷ on O_B (the complementary shear that keeps the
unit's moment balanced: τ_xy = F/(2 L cos θ) = τ_yx).
"""

from __future__ import annotations

import math

import numpy as np

LOAD_CASES = ("tension_y", "tension_x", "compression_y", "compression_x", "shear")

# (first disk, second disk) per contact; disk index 0=A, 1=B, 2=C, None=D (fixed).
_PAIRS = ((None, 0), (0, 1), (2, 1), (None, 2), (2, 0))


def _normals(theta: float) -> np.ndarray:
    s, c = math.sin(theta), math.cos(theta)
    return np.array([[c, s], [c, -s], [c, s], [c, -s], [0.0, 1.0]])


def _kinematics(theta: float) -> tuple[np.ndarray, np.ndarray]:
    """Matrices Bn, Bs (5x6): Δ_n = Bn·u and Δ_s = Bs·u with u = (Δ1..Δ6) — eq. 2 read as above."""
    normals = _normals(theta)
    bn = np.zeros((5, 6))
    bs = np.zeros((5, 6))
    for i, ((first, second), nv) in enumerate(zip(_PAIRS, normals)):
        tv = np.array([nv[1], -nv[0]])  # n turned 90° clockwise
        for disk, sign in ((second, 1.0), (first, -1.0)):
            if disk is None:
                continue
            bn[i, 2 * disk:2 * disk + 2] += sign * nv
            bs[i, 2 * disk:2 * disk + 2] += sign * tv
    return bn, bs


def load_vector(case: str, theta: float, force: float = 1.0) -> np.ndarray:
    """External forces on (A_x, A_y, B_x, B_y, C_x, C_y) for a load case of magnitude ``force``."""
    p = np.zeros(6)
    if case in ("tension_y", "compression_y"):
        sign = 1.0 if case == "tension_y" else -1.0
        p[1], p[5] = sign * force, -sign * force
    elif case in ("tension_x", "compression_x"):
        p[2] = force if case == "tension_x" else -force
    elif case == "shear":
        p[0], p[4], p[3] = force, -force, force * math.tan(theta)
    else:
        raise ValueError(f"unknown load case {case!r}; choose one of {', '.join(LOAD_CASES)}")
    return p


def solve_unit(theta_deg: float, kn: float = 1.0, ks: float | None = None, kk: float | None = None,
               case: str = "tension_y", force: float = 1.0) -> dict:
    """Solve eqs. 1 (equilibrium), 2 (compatibility) and 4 (contact law) of the unit for one load case.

    Give ``kn`` and either ``ks`` or ``kk`` (= kn/ks).  ``kn``/``ks`` may also be length-5 sequences
    (one per contact) for checks beyond the paper, which takes them equal at every contact (eq. 5).
    Equilibrium is K·u = P with K = Bnᵀ kn Bn + Bsᵀ ks Bs (the virtual-work form of eq. 1).
    Returns ``fn``, ``fs`` (5 contact forces, tension / clockwise positive), ``delta`` (Δ1..Δ6),
    ``dn``, ``ds`` (contact displacements) and ``residual`` (max |equilibrium error|).
    """
    if ks is None:
        if kk is None:
            raise ValueError("give ks or kk")
        ks = np.asarray(kn, dtype=float) / kk
    theta = math.radians(theta_deg)
    kn_v = np.broadcast_to(np.asarray(kn, dtype=float), (5,))
    ks_v = np.broadcast_to(np.asarray(ks, dtype=float), (5,))
    bn, bs = _kinematics(theta)
    stiffness = bn.T @ (kn_v[:, None] * bn) + bs.T @ (ks_v[:, None] * bs)
    p = load_vector(case, theta, force)
    u = np.linalg.solve(stiffness, p)
    dn, ds = bn @ u, bs @ u
    fn, fs = kn_v * dn, ks_v * ds
    residual = float(np.max(np.abs(bn.T @ fn + bs.T @ fs - p)))
    return {"case": case, "theta_deg": theta_deg, "fn": fn, "fs": fs, "delta": u, "dn": dn, "ds": ds,
            "residual": residual}


def elastic_constants(theta_deg: float, kk: float, E_c: float = 1.0, rr: float = 1 / 2.67) -> dict:
    """E_x, E_y (eqs. 14-15) and ν_yx, ν_xy (eqs. 17-18) measured on the solved unit.

    k_n = E_c·A/L with A = 2 Rmin·t, t = 1 (eq. 5), i.e. k_n = 2 E_c RR; L drops out of E and ν.
    ν_yx is -ε_x/ε_y under σ_y, ν_xy is -ε_y/ε_x under σ_x (the paper's eqs. 17, 18).
    """
    theta = math.radians(theta_deg)
    kn = 2.0 * E_c * rr
    length = 1.0  # any L: strains and stresses both scale with it
    width, height = 2 * length * math.cos(theta), 2 * length * math.sin(theta)
    ty = solve_unit(theta_deg, kn=kn, kk=kk, case="tension_y")
    tx = solve_unit(theta_deg, kn=kn, kk=kk, case="tension_x")
    ey_y = (ty["delta"][1] - ty["delta"][5]) / height
    ex_y = ty["delta"][2] / width
    ex_x = tx["delta"][2] / width
    ey_x = (tx["delta"][1] - tx["delta"][5]) / height
    sigma_y, sigma_x = 1.0 / width, 1.0 / height
    return {"Ex": sigma_x / ex_x, "Ey": sigma_y / ey_y, "nu_yx": -ex_y / ey_y, "nu_xy": -ey_x / ex_x}
