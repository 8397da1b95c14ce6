"""The paper's equations and the model's constants: the one home of each formula slt uses.

Section 2.3's macro-micro relations (eqs. 9-26) with their coefficients as arguments, forward (micro
parameters -> macro property) and inverse (macro property -> micro parameter), plus the geometry of
the 2D contact-bond model (RR, unit thickness, bond area, the Brazilian stress).  Pure arithmetic, so
every function takes floats or numpy arrays alike, and the standard library only at import: the fake
YADE of the tests and the synthetic plan results reuse these forms.  All SI.  The Mohr-Coulomb fits
through measured peaks (and their R^2) live here too, so every command reads an envelope the same way.
"""

from __future__ import annotations

import math

from .errors import InputError

# -- constants of the 2D model ---------------------------------------------------------------------
THICKNESS = 1.0      # m; PFC2D's unit out-of-plane thickness t of disks and bonds
BOND_GAP = 0.0       # bond pairs with gap <= BOND_GAP*(R1+R2); genesis overlaps already give N >= 3.5
BOND_RANGE_MAX = 2.0  # the longest bond range gamma measured stable (docs/stability.md)
LOCKED_STRESS = 1e5  # Pa, locked-in isotropic stress of a bonded specimen (sets the genesis kn)


# -- geometry -----------------------------------------------------------------------------------------
def rr(ratio):
    """RR = 1/(1 + Rmax/Rmin) = Rmin/L (section 1.2, after eq. 7)."""
    return 1.0 / (1.0 + ratio)


def bond_area(r1, r2, thickness=THICKNESS):
    """Cross-section of a contact bond between two disks: 2 min(R1, R2) t (PFC2D's contact bond)."""
    return 2.0 * min(r1, r2) * thickness


def mean_disk_area(rmin, ratio):
    """Mean area of one disk with radii uniform in [Rmin, Rmax] (as PFC draws them)."""
    a, b = rmin, rmin * ratio
    return math.pi * (a * a + a * b + b * b) / 3.0


def brazilian_stress(force, diameter, thickness=THICKNESS):
    """Brazilian tensile strength of a disc: sigma_t = 2F/(pi D t)."""
    return 2.0 * force / (math.pi * diameter * thickness)


# -- tension: eqs. 9 and 10 -----------------------------------------------------------------------------
def eq9_k(kk, a_d, b_d):
    """Eq. 9's K_D = sigma_t/(sigma_cn RR) = a_D + b_D/(kk + 1)."""
    return a_d + b_d / (kk + 1.0)


def eq9(sigma_cn, RR, kk, a_d, b_d):
    """Eq. 9: sigma_t = sigma_cn RR (a_D + b_D/(kk + 1))."""
    return sigma_cn * RR * eq9_k(kk, a_d, b_d)


def eq10_k(kk, c_d, d_d):
    """Eq. 10's sigma_t/(sigma_cn (1 - RR)) = c_D + c_D^3/(kk + d_D)."""
    return c_d + c_d ** 3 / (kk + d_d)


def eq10(sigma_cn, RR, kk, c_d, d_d):
    """Eq. 10: sigma_t = sigma_cn (1 - RR)(c_D + c_D^3/(kk + d_D))."""
    return sigma_cn * (1.0 - RR) * eq10_k(kk, c_d, d_d)


# -- Brazilian: eq. 11 ----------------------------------------------------------------------------------
def eq11(sigma_cn, RR, k_b):
    """Eq. 11: sigma_t = sigma_cn RR K_B."""
    return sigma_cn * RR * k_b


def eq11_sigma_cn(sigma_t, RR, k_b):
    """Eq. 11 solved for sigma_cn."""
    return sigma_t / (RR * k_b)


# -- UCS: eqs. 12 and 13 --------------------------------------------------------------------------------
def eq12_k(kk, a_u, b_u):
    """Eq. 12's fc/(sigma_cn (1 - RR)) = a_U + b_U/(kk - 1) (pole at kk = 1)."""
    return a_u + b_u / (kk - 1.0)


def eq12(sigma_cn, RR, kk, a_u, b_u):
    """Eq. 12 (compression-induced tension): fc = sigma_cn (1 - RR)(a_U + b_U/(kk - 1))."""
    return sigma_cn * (1.0 - RR) * eq12_k(kk, a_u, b_u)


def eq12_sigma_cn(fc, RR, kk, a_u, b_u):
    """Eq. 12 solved for sigma_cn."""
    return fc / ((1.0 - RR) * eq12_k(kk, a_u, b_u))


def eq13_k(kk, c_u, d_u):
    """Eq. 13's fc/(tau_cs RR) = c_U + d_U (kk + 1)."""
    return c_u + d_u * (kk + 1.0)


def eq13(tau_cs, RR, kk, c_u, d_u):
    """Eq. 13 (compression-induced shear): fc = tau_cs RR (c_U + d_U (kk + 1))."""
    return tau_cs * RR * eq13_k(kk, c_u, d_u)


def eq13_tau_cs(fc, RR, kk, c_u, d_u):
    """Eq. 13 solved for tau_cs."""
    return fc / (RR * eq13_k(kk, c_u, d_u))


# -- elasticity: eqs. 16 and 19 -------------------------------------------------------------------------
def eq16_shape(kk, e_u, f_u, g_u):
    """Eq. 16's E/(2 E_c RR) = e_U + f_U/(kk + g_U)."""
    return e_u + f_u / (kk + g_u)


def eq16(E_c, RR, kk, e_u, f_u, g_u):
    """Eq. 16: E = 2 E_c RR (e_U + f_U/(kk + g_U))."""
    return 2.0 * E_c * RR * eq16_shape(kk, e_u, f_u, g_u)


def eq16_e_c(E, RR, kk, e_u, f_u, g_u):
    """Eq. 16 solved for E_c."""
    return E / (2.0 * RR * eq16_shape(kk, e_u, f_u, g_u))


def e_line(E_c, RR, k_e):
    """Table 9's straight line at a fixed kk: E = E_c RR K_E."""
    return E_c * RR * k_e


def eq19(kk, h_u):
    """Eq. 19: nu = (kk - 1)/(h_U kk + 1)."""
    return (kk - 1.0) / (h_u * kk + 1.0)


def eq19_kk(nu, h_u):
    """Eq. 19 solved for kk: (1 + nu)/(1 - h_U nu); valid for nu < 1/h_U."""
    return (1.0 + nu) / (1.0 - h_u * nu)


def eq19_h_u(nu, kk):
    """Eq. 19 solved for h_U at a measured (kk, nu)."""
    return ((kk - 1.0) / nu - 1.0) / kk


# -- Mohr-Coulomb: eqs. 23, 25 and 26 -------------------------------------------------------------------
def eq23(c, phi, sigma3):
    """Eq. 23: sigma1 = 2c tan(45 + phi/2) + sigma3 tan^2(45 + phi/2) (phi in radians)."""
    k = math.tan(math.pi / 4.0 + phi / 2.0)
    return 2.0 * c * k + sigma3 * k * k


def eq23_c_phi(slope, intercept):
    """Eq. 23 solved from the line sigma1 = intercept + slope sigma3: (c, phi in radians)."""
    k = math.sqrt(slope)  # tan(45 + phi/2)
    return intercept / (2.0 * k), 2.0 * (math.atan(k) - math.pi / 4.0)


def r_squared(y, yhat) -> float:
    """The centred coefficient of determination 1 - SS_res/SS_tot (a constant y: 1 if met exactly, else 0)."""
    import numpy as np  # at call time: this module needs the standard library only at import

    y, yhat = np.asarray(y, float), np.asarray(yhat, float)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    ss_res = float(np.sum((y - yhat) ** 2))
    if ss_tot == 0.0:
        return 1.0 if ss_res == 0.0 else 0.0
    return 1.0 - ss_res / ss_tot


def mohr_coulomb(normal_stresses, peaks) -> tuple[float, float, float]:
    """Least-squares line tau = c + sigma_n tan(phi) through (normal stress, peak shear stress) pairs:
    (c, tan(phi), R^2), in the units given.  Pairs with a non-finite value are left out; needs two or
    more distinct normal stresses."""
    import numpy as np

    s, t = np.asarray(normal_stresses, dtype=float), np.asarray(peaks, dtype=float)
    if s.shape != t.shape or s.ndim != 1:
        raise InputError("mohr_coulomb: normal stresses and peaks must be two lists of equal length")
    ok = np.isfinite(s) & np.isfinite(t)
    s, t = s[ok], t[ok]
    if len(np.unique(s)) < 2:
        raise InputError("mohr_coulomb: needs peaks at two or more different normal stresses")
    slope, intercept = np.polyfit(s, t, 1)
    return float(intercept), float(slope), r_squared(t, intercept + slope * s)


def mohr_coulomb_principal(confinings, sigma1_peaks) -> tuple[float, float]:
    """(c, phi in radians) from biaxial peaks: ``mohr_coulomb``'s line sigma1 = b + N sigma3 read by
    eq. 23 (N = tan^2(45 + phi/2), b = 2c tan(45 + phi/2))."""
    try:
        b, n, _ = mohr_coulomb(confinings, sigma1_peaks)
    except InputError:
        raise InputError("mohr_coulomb_principal: needs peaks at two or more confining stresses "
                         "(two lists of equal length)") from None
    if not n > 0:
        raise InputError("mohr_coulomb_principal: sigma1 does not grow with confinement; no friction angle")
    c, phi = eq23_c_phi(n, b)
    return float(c), float(phi)


def eq25_tensile(sigma_cn, ratio, a_n):
    """Eq. 25, bonds failing in tension: c = a_n sigma_cn/(Rmax/Rmin)."""
    return sigma_cn / ratio * a_n


def eq25_shear(tau_cs, RR, a_s):
    """Eq. 25, bonds failing in shear: c = a_s tau_cs RR."""
    return tau_cs * RR * a_s


def eq26(mu, b_s, c_s, d_s):
    """Eq. 26: tan(phi) = b_s (1 - c_s/(mu + d_s))."""
    return b_s * (1.0 - c_s / (mu + d_s))
