"""Closed forms of section 1 against the paper's own numbers (eq. 25-26 text, table 6)."""

import math

import pytest

from slt_cli.errors import InputError
from slt_cli.theory import unit


def test_m_n_rr_definitions():
    assert unit.m_of(30, 3.5) == pytest.approx(1 + 0.25 + 0.75 * 3.5)
    assert unit.n_of(30, 3.5) == pytest.approx(1.25 * 3.5 + 0.75)
    assert unit.rr_of(1.67) == pytest.approx(1 / 2.67)
    assert unit.rr_of(2.0) == pytest.approx(1 / 3)  # section 4's RR


def test_eq25_and_eq26_reproduce_the_printed_ranges_at_kk_3_5():
    lo, hi = unit.shear_coefficients(30, 3.5), unit.shear_coefficients(45, 3.5)
    assert round(lo["a_n"], 2) == 1.15 and round(hi["a_n"], 2) == 1.50     # text: 1.15-1.51
    assert round(lo["a_s"], 2) == 6.33 and round(hi["a_s"], 2) == 4.60     # text: 4.6-6.33
    assert round(lo["b_s"], 3) == 0.122 and round(hi["b_s"], 3) == 0.144   # text: 0.122-0.144
    assert round(lo["c_s"], 3) == -1.518 and round(hi["c_s"], 2) == -0.77  # text: -1.518 to -0.77
    assert round(lo["d_s"], 3) == 0.214                                    # text: 0.214
    assert hi["d_s"] == pytest.approx(0.227, abs=1.5e-3)                   # text: 0.227; we get 0.2257


def test_eq22_24_cohesion_is_mohr_coulomb_of_eq22():
    """c of eq. 24 follows from eq. 22 with tan²(45°+φ/2) = 1/(2tan²θ)."""
    for theta in (30, 35, 40, 45):
        k = unit.shear_coefficients(theta, 3.5)
        t = math.tan(math.radians(theta))
        n_phi = 1 / (2 * t * t)
        sigma1_uniaxial = unit.m_of(theta, 3.5) / math.sin(math.radians(theta)) ** 2  # τcs RR = 1
        assert k["N_22"] == pytest.approx(n_phi)
        assert k["a_s"] == pytest.approx(sigma1_uniaxial / (2 * math.sqrt(n_phi)))


def test_friction_coefficient_eq26():
    k = unit.shear_coefficients(30, 3.5)
    assert unit.friction_coefficient(30, 3.5, 1.7) == pytest.approx(k["b_s"] * (1 - k["c_s"] / (1.7 + k["d_s"])))


def test_table6_theoretical_column_is_reproduced():
    rows = unit.table6_rows()
    assert set(rows) == set(unit.TABLE6_PRINTED)
    for coef, row in rows.items():
        lo, hi = row["computed"]
        plo, phi = row["printed"]
        # the paper rounds to 2 decimals; b_U's lower end prints 5.67 for 2/(cos45°·sin²45°) = 5.657
        tol = 0.015 if coef == "b_U" else 0.006
        assert lo == pytest.approx(plo, abs=tol), coef
        assert hi == pytest.approx(phi, abs=tol), coef


def test_table6_shape_for_compare():
    ranges = unit.table6()
    assert ranges["a_D"] == pytest.approx((2.0, 2 * math.sqrt(3)))
    assert ranges["h_U"] == pytest.approx((1.0, 3.0))


def test_coefficients_rebuild_table2_strengths():
    from slt_cli.theory.modes import table2_strengths
    for theta in (30, 37.5, 45):
        for kk in (1.5, 3.5, 11):
            rr = unit.rr_of(1.67)
            t2 = table2_strengths(theta, kk, 1.67)
            k = unit.strength_factors(theta, kk)
            assert t2[1]["tension"] == pytest.approx(rr * k["K_D_9"])
            assert t2[2]["tension"] == pytest.approx((1 - rr) * k["K_D_10"])
            assert t2[3]["tension"] == pytest.approx((1 - rr) * k["K_N_12"])
            assert t2[3]["shear"] == pytest.approx(rr * k["K_s_13x"])
            assert t2[4]["shear"] == pytest.approx(rr * k["K_s_13y"])


def test_summary_has_the_named_keys():
    out = unit.summary(40, 2.0, 2.0)
    for key in ("m", "n", "RR", "a_D", "b_D", "c_D", "d_D", "a_U", "b_U", "c_U", "d_U", "e_U", "f_U", "g_U",
                "h_U", "Ex_over_Ec", "Ey_over_Ec", "nu_yx", "nu_xy", "a_n", "a_s", "b_s", "c_s", "d_s"):
        assert isinstance(out[key], float), key


@pytest.mark.parametrize("kwargs", [dict(theta_deg=0, kk=3.5), dict(theta_deg=90, kk=3.5),
                                    dict(theta_deg=-5, kk=3.5), dict(theta_deg=30, kk=0),
                                    dict(theta_deg=30, kk=-1), dict(theta_deg=30, kk=float("nan")),
                                    dict(theta_deg=30, kk=3.5, ratio=0.5),
                                    dict(theta_deg=30, kk=3.5, strength_ratio=0)])
def test_out_of_range_inputs_raise_input_error(kwargs):
    with pytest.raises(InputError) as err:
        unit.check_inputs(**kwargs)
    assert "\n" not in str(err.value)
