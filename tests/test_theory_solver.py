"""The unit's linear solver (eqs. 1, 2, 4) against the closed forms of eqs. 6-8, 14-15, 17-18."""

import math

import numpy as np
import pytest

from slt_cli.theory import solver, unit

THETAS = np.linspace(30.0, 45.0, 7)
KKS = (1.0, 1.5, 2.0, 3.5, 6.0, 11.0)
GRID = [(float(t), k) for t in THETAS for k in KKS]


@pytest.mark.parametrize("case", ["tension_y", "tension_x", "compression_y", "compression_x", "shear"])
def test_contact_forces_and_displacements_match_eqs_6_to_8(case):
    for theta, kk in GRID:
        kn = 7.3  # any kn: forces do not depend on it, displacements scale as 1/kn
        res = solver.solve_unit(theta, kn=kn, kk=kk, case=case, force=2.0)
        closed = unit.contact_forces(case, theta, kk, force=2.0, kn=kn)
        assert res["residual"] < 1e-12
        np.testing.assert_allclose(res["fn"], closed["fn"], atol=1e-12, err_msg=f"{case} θ={theta} kk={kk}")
        np.testing.assert_allclose(res["fs"], closed["fs"], atol=1e-12, err_msg=f"{case} θ={theta} kk={kk}")
        np.testing.assert_allclose(res["delta"], closed["delta"], atol=1e-12, err_msg=f"{case} θ={theta} kk={kk}")


def test_printed_eq1_holds_for_the_solver_forces():
    """Eq. 1 as printed (six equilibrium equations, tension y) is satisfied by the solved forces."""
    theta, kk, F = 37.0, 3.5, 1.0
    s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
    r = solver.solve_unit(theta, kn=1.0, kk=kk, case="tension_y", force=F)
    fn, fs = r["fn"], r["fs"]
    eqs = [F - (fn[4] + (fn[0] + fn[1]) * s + (fs[1] - fs[0]) * c),
           fs[4] + (fs[1] + fs[0]) * s + (fn[0] - fn[1]) * c,
           (fn[2] - fn[1]) * s - (fs[1] + fs[2]) * c,
           (fs[1] - fs[2]) * s - (fn[2] + fn[1]) * c,
           fs[4] + (fs[2] + fs[3]) * s + (fn[2] - fn[3]) * c,
           F - (fn[4] + (fn[3] + fn[2]) * s + (fs[3] - fs[2]) * c)]
    np.testing.assert_allclose(eqs, 0.0, atol=1e-12)


def test_eq2_as_read_and_the_printed_lines_3_and_9_do_not_hold():
    """Our reading of eq. 2 holds; the extracted line 3 (Δ3 for Δ5) and line 9 (Δn5 for Δs5) do not."""
    theta, kk = 35.0, 3.5
    s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
    r = solver.solve_unit(theta, kn=1.0, kk=kk, case="tension_x")
    d = r["delta"]
    dn, ds = r["dn"], r["ds"]
    assert d[4] == pytest.approx(-ds[3] * s + dn[3] * c)          # line 3 read with Δ5
    assert d[2] != pytest.approx(-ds[3] * s + dn[3] * c)          # line 3 as printed
    assert d[0] - d[4] == pytest.approx(ds[4], abs=1e-14)         # line 9 read with Δs5
    r_shear = solver.solve_unit(theta, kn=1.0, kk=kk, case="shear")
    assert r_shear["delta"][0] - r_shear["delta"][4] == pytest.approx(r_shear["ds"][4])
    assert r_shear["delta"][0] - r_shear["delta"][4] != pytest.approx(r_shear["dn"][4], abs=1e-6)


def test_printed_eq8_displacement_delta4_is_twice_delta2():
    r = solver.solve_unit(40.0, kn=1.0, kk=3.5, case="shear")
    d = r["delta"]
    assert d[3] == pytest.approx(2 * d[1])
    assert d[5] == pytest.approx(d[1])
    assert d[3] != pytest.approx(d[1])  # the printed Δ2 = Δ4 fails


@pytest.mark.parametrize("ratio", [1.2, 1.67, 2.0])
def test_elastic_constants_match_eqs_14_15_17_18(ratio):
    rr = unit.rr_of(ratio)
    for theta, kk in GRID:
        got = solver.elastic_constants(theta, kk, E_c=10e9, rr=rr)
        assert got["Ex"] / 10e9 == pytest.approx(unit.ex_over_ec(theta, kk, rr), rel=1e-12)
        assert got["Ey"] / 10e9 == pytest.approx(unit.ey_over_ec(theta, kk, rr), rel=1e-12)
        assert got["nu_yx"] == pytest.approx(unit.nu_yx(theta, kk), abs=1e-12)
        assert got["nu_xy"] == pytest.approx(unit.nu_xy(theta, kk), abs=1e-12)


def test_elastic_coefficient_forms_rebuild_eq_16_and_19():
    for theta, kk in GRID:
        e = unit.modulus_coefficients(theta)
        rr = 0.3
        assert unit.ey_over_ec(theta, kk, rr) == pytest.approx(2 * rr * (e["e_U"] + e["f_U"] / (kk + e["g_U"])))
        assert unit.ex_over_ec(theta, kk, rr) == pytest.approx(
            2 * rr * (e["e_U_x"] + e["f_U_x"] / (kk + e["g_U_x"])))
        h = unit.poisson_coefficients(theta)
        assert unit.nu_yx(theta, kk) == pytest.approx((kk - 1) / (h["h_U"] * kk + 1))
        assert unit.nu_xy(theta, kk) == pytest.approx((kk - 1) / (h["h_U_xy"] * kk + 1))


def test_isotropic_contacts_give_zero_poisson_ratio_and_kn_scaling():
    """kk = 1: no lateral strain; E is linear in E_c (kn = 2 E_c RR)."""
    got = solver.elastic_constants(38.0, 1.0, E_c=1.0, rr=0.4)
    assert got["nu_yx"] == pytest.approx(0.0, abs=1e-14) and got["nu_xy"] == pytest.approx(0.0, abs=1e-14)
    twice = solver.elastic_constants(38.0, 1.0, E_c=2.0, rr=0.4)
    assert twice["Ey"] == pytest.approx(2 * got["Ey"])


def test_per_contact_stiffness_changes_the_answer():
    """The solver takes one kn per contact; a stiffer C5 must lower f_n1..4 under tension y."""
    base = solver.solve_unit(35.0, kn=1.0, kk=3.5, case="tension_y")
    stiff = solver.solve_unit(35.0, kn=[1, 1, 1, 1, 5], ks=[1 / 3.5] * 5, case="tension_y")
    assert stiff["fn"][0] < base["fn"][0]
    assert stiff["residual"] < 1e-12


def test_eq20_superposition_differs_from_printed_by_sin2_term():
    """Eq. 20 rederived from eqs. 6 + 8 (solver) is the ``*_unit`` form, above the printed
    a_n by 1 + sin²θ/(m kk(1+sin²θ)) (1.5-3 % at kk = 3.5)."""
    for theta, kk in GRID:
        s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
        L, rr = 1.0, 0.37
        shear = solver.solve_unit(theta, kn=1.0, kk=kk, case="shear", force=2 * L * c)      # τ = 1
        comp = solver.solve_unit(theta, kn=1.0, kk=kk, case="compression_y", force=2 * L * c)  # σ = 1
        # C1 reaches its tensile strength 2 Rmin σcn (σcn = 1): τ_f = X σcn + Y σ
        X = 2 * rr * L / shear["fn"][0]
        Y = -comp["fn"][0] / shear["fn"][0]
        k = unit.shear_coefficients(theta, kk)
        assert X == pytest.approx(rr * k["a_n_unit"] / s, rel=1e-12)
        assert Y == pytest.approx(k["b_20_unit"], rel=1e-12)
        m = unit.m_of(theta, kk)
        # the printed a_n and b carry an extra + sin²θ in the denominator
        assert k["a_n_unit"] / k["a_n"] == pytest.approx(1 + s * s / (m * kk * (1 + s * s)), rel=1e-12)
        assert k["b_20_unit"] / k["b_20"] == pytest.approx(1 + s * s / (m * kk * (1 + s * s)), rel=1e-12)
