"""Table 2 against the unit solver: the first bond to break, over a grid of θ, kk, ratio, τcs/σcn."""

import math

import pytest

from slt_cli.theory import modes

THETAS = (30.0, 33.0, 36.0, 39.0, 42.0, 45.0)
KKS = (1.0, 1.5, 2.0, 3.5, 6.0, 11.0)
STRENGTH_RATIOS = (0.1, 0.3, 0.5, 1.0, 2.0, 5.0, 20.0)


def _geometric_ratio(theta):
    """Unit 5's own Rmax/Rmin: sinθ = Rmax/(Rmin+Rmax)."""
    s = math.sin(math.radians(theta))
    return s / (1 - s)


@pytest.mark.parametrize("ratio", ["unit5", 1.2, 1.67, 2.0])
def test_table2_strength_equals_first_bond_failure_of_the_solved_unit(ratio):
    for theta in THETAS:
        r = _geometric_ratio(theta) if ratio == "unit5" else ratio
        for kk in KKS:
            for sr in STRENGTH_RATIOS:
                for row in modes.failure_modes(theta, kk, r, sr):
                    got = modes.unit_strength(row["load_case"], theta, kk, r, sr)
                    assert got["strength_over_sigma_cn"] == pytest.approx(row["strength_over_sigma_cn"], rel=1e-9), (
                        theta, kk, r, sr, row)
                    assert (got["kind"] == "tension") == row["mode"].endswith("tension"), (theta, kk, r, sr, row)


def test_mode_names_switch_at_the_criterion():
    theta, kk, ratio = 30.0, 3.5, 1.67
    table = modes.table2_strengths(theta, kk, ratio)
    for row in (1, 2, 3, 5):
        crit = table[row]["criterion"]
        below = modes.failure_modes(theta, kk, ratio, crit * 0.99)[row - 1]
        above = modes.failure_modes(theta, kk, ratio, crit * 1.01)[row - 1]
        assert below["mode"].endswith("shear") and above["mode"].endswith("tension")
        assert below["governing_bond"] == "tau_cs" and above["governing_bond"] == "sigma_cn"
        # at the criterion both strengths agree: continuity of strength_over_sigma_cn
        assert below["strength_over_sigma_cn"] == pytest.approx(above["strength_over_sigma_cn"], rel=0.02)


def test_names_and_row_4_has_no_tension_mode():
    names = [r["mode"] for r in modes.failure_modes(40.0, 3.5, 1.67, 100.0)]
    assert names == ["tension-induced tension", "tension-induced tension", "compression-induced tension",
                     "compression-induced shear", "shear-induced tension"]
    names = [r["mode"] for r in modes.failure_modes(40.0, 3.5, 1.67, 0.01)]
    assert names == ["tension-induced shear", "tension-induced shear", "compression-induced shear",
                     "compression-induced shear", "shear-induced shear"]


def test_row5_criterion_is_not_the_printed_one():
    """Printed criterion (2Rmin/Rmax)(1+sin²θ)kk/cosθ = 6.05 at 30°, kk 3.5, 1.67; at τcs/σcn = 3 the
    unit fails in tension (C1), which only the corrected criterion 0.237 predicts."""
    s, c = 0.5, math.sqrt(3) / 2
    printed = 2 / 1.67 * (1 + s * s) * 3.5 / c
    assert printed > 3
    row5 = modes.failure_modes(30.0, 3.5, 1.67, 3.0)[4]
    assert row5["criterion"] == pytest.approx(2 / 1.67 * c / ((1 + s * s) * 3.5))
    assert row5["mode"] == "shear-induced tension"
    assert modes.unit_strength("shear", 30.0, 3.5, 1.67, 3.0)["kind"] == "tension"


def test_row3_has_no_tension_mode_when_kk_at_most_1():
    row3 = modes.failure_modes(35.0, 1.0, 1.67, 50.0)[2]
    assert row3["mode"] == "compression-induced shear" and row3["criterion"] is None
