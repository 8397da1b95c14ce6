"""The one Mohr-Coulomb fit (equations.mohr_coulomb and its sigma1-sigma3 reading) against closed forms:
peaks made from a known c and phi give them back, wherever slt fits an envelope."""

import math

import numpy as np
import pandas as pd
import pytest

from slt_cli import equations as eq
from slt_cli.calibrate import levers
from slt_cli.errors import InputError
from slt_cli.plans import fit

C, PHI = 8e6, math.radians(35)


def test_tau_sigma_fit_gives_back_c_tan_phi_and_a_perfect_r2():
    s = np.array([0.0, 2e6, 5e6, 10e6])
    c, tanphi, r2 = eq.mohr_coulomb(s, C + s * math.tan(PHI))
    assert c == pytest.approx(C) and tanphi == pytest.approx(math.tan(PHI)) and r2 == pytest.approx(1.0)


def test_tau_sigma_fit_leaves_out_non_finite_pairs_and_scores_scatter():
    s = np.array([0.0, 2e6, 5e6, 10e6, math.nan])
    t = C + s * math.tan(PHI) + np.array([0.3e6, -0.3e6, 0.3e6, -0.3e6, 0.0])
    c, tanphi, r2 = eq.mohr_coulomb(s, t)
    slope, intercept = np.polyfit(s[:4], t[:4], 1)
    assert (c, tanphi) == pytest.approx((intercept, slope)) and 0.9 < r2 < 1.0


def test_tau_sigma_fit_needs_two_normal_stresses():
    with pytest.raises(InputError, match="two or more different normal stresses"):
        eq.mohr_coulomb([1e6, 1e6], [2e6, 3e6])
    with pytest.raises(InputError, match="equal length"):
        eq.mohr_coulomb([1e6, 2e6], [2e6])


def test_principal_fit_gives_back_c_phi_of_eq23():
    s3 = np.array([0.0, 1e6, 6e6])
    assert eq.mohr_coulomb_principal(s3, eq.eq23(C, PHI, s3)) == pytest.approx((C, PHI))
    with pytest.raises(InputError, match="does not grow"):
        eq.mohr_coulomb_principal([0.0, 1e6], [50e6, 40e6])
    with pytest.raises(InputError, match="two or more confining stresses"):
        eq.mohr_coulomb_principal([1e6], [50e6])


def test_calibration_and_plan_fits_are_the_same_fit():
    s3 = [0.0, 2e6, 10e6]
    assert levers.mohr_coulomb(dict(zip(s3, eq.eq23(C, PHI, np.array(s3))))) == pytest.approx((C, PHI))
    assert levers.mohr_coulomb({0.0: 50e6, 1e6: 50.5e6}) is None  # N_phi <= 1: no friction angle
    assert levers.mohr_coulomb({1e6: 50e6}) is None
    sn = [1.0, 3.0, 5.0]  # MPa, as plan H's results table holds them
    frame = pd.DataFrame({"status": "ok", "rmin_mm": 0.2, "ratio": 1.67, "normal_stress_MPa": sn,
                          "tau_peak_MPa": [C / 1e6 + x * math.tan(PHI) for x in sn]})
    row = fit.shear_envelopes(frame, fit.GEOMETRY).iloc[0]
    assert row.c_MPa == pytest.approx(C / 1e6) and row.phi_deg == pytest.approx(35.0) and row.r2 == pytest.approx(1)


def test_a_seeds_values_get_c_phi_only_with_every_lab_peak():
    lab = [{"confining": 2e6}, {"confining": 10e6}]
    vals = {"fc": 60e6}
    for t in lab:
        vals.update(levers.run_values("biaxial", t["confining"], {"sigma1_peak": eq.eq23(C, PHI, t["confining"])}))
    vals.update(levers.run_values("ucs", 0.0, {"fc": 60e6, "E": 9e9, "nu": math.nan, "E_window_top": 0.5}))
    assert set(vals) == {"fc", "E", "triaxial@2MPa", "triaxial@10MPa"}  # nu not finite: left out
    levers.add_mohr_coulomb(vals, lab)
    assert (vals["c"], vals["phi"]) == pytest.approx((C, PHI))
    short = {"triaxial@2MPa": vals["triaxial@2MPa"]}
    levers.add_mohr_coulomb(short, lab)
    assert "c" not in short
