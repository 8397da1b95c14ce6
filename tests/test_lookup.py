"""Reading coefficients: exact strength ratio, linear in Rmin and Rmax/Rmin, nearest cells beyond the table."""

from __future__ import annotations

import pytest

from slt_cli.errors import TableError
from slt_cli.lookup import load


@pytest.fixture(scope="module")
def paper():
    return load("paper")


def test_step5_a_u_b_u_interpolate_between_the_015_and_03_rows(paper):
    a = paper.lookup("a_U", rmin=2e-4, ratio=2, strength_ratio=2)
    b = paper.lookup("b_U", rmin=2e-4, ratio=2, strength_ratio=2)
    assert round(a.value, 3) == 1.636 and a.value == pytest.approx(1.635, abs=1e-3)
    assert round(b.value, 3) == 1.448
    assert a.method == "linear in Rmin"
    assert [c.rmin_mm for c in a.cells] == [0.15, 0.3]
    assert [c.value for c in a.cells] == [1.723, 1.461]
    assert a.weights == pytest.approx((2 / 3, 1 / 3))
    assert all(c.table == "8" and "table 8" in c.source for c in a.cells)


def test_eq13_coefficients_at_strength_ratio_1_use_the_01_and_03_rows(paper):
    c = paper.lookup("c_U", rmin=2e-4, ratio=2, strength_ratio=1)
    d = paper.lookup("d_U", rmin=2e-4, ratio=2, strength_ratio=1)
    assert [x.rmin_mm for x in c.cells] == [0.1, 0.3]
    assert c.value == pytest.approx(3.1045)  # paper's estimate 3.095 (errata)
    assert d.value == pytest.approx(0.339)  # paper's estimate 0.257 (errata)


@pytest.mark.parametrize("coefficient, sr, value", [
    ("h_U", 1, 1.871), ("h_U", 2, 1.983), ("e_U", None, 0.422), ("f_U", None, 2.453), ("g_U", None, 2.274),
    ("K_B", None, 0.817),
])
def test_exact_cells_of_the_sandstone_steps(paper, coefficient, sr, value):
    got = paper.lookup(coefficient, rmin=2e-4, ratio=2, strength_ratio=sr)
    assert got.method == "exact" and got.value == value and len(got.cells) == 1


def test_strength_ratio_is_ignored_by_tables_without_one(paper):
    assert paper.lookup("e_U", 2e-4, 2, strength_ratio=7).value == 0.422


def test_bins_of_table7(paper):
    assert paper.lookup("a_fc", strength_ratio=1.5).value == 1.591
    assert paper.lookup("a_fc", strength_ratio=2.0).value == 1.591  # upper edge is inclusive
    assert paper.lookup("a_plus_b_fc", strength_ratio=1).value == 1.388
    with pytest.raises(TableError, match=r"table 7 .*a_fc has no strength ratio 0.45; available: 0.25-0.428"):
        paper.lookup("a_fc", strength_ratio=0.45)


def test_rmin_outside_the_rows_raises_when_strict(paper):
    with pytest.raises(TableError) as err:
        paper.lookup("a_U", rmin=0.5e-3, ratio=2, strength_ratio=2, extrapolate=False)
    msg = str(err.value)
    assert "table 8" in msg and "a_U" in msg and "0.15-0.3 mm" in msg and "0.5 mm" in msg


def test_rmin_outside_the_rows_takes_the_nearest_cell_and_warns(paper):
    got = paper.lookup("a_U", rmin=0.5e-3, ratio=2, strength_ratio=2)
    assert got.value == 1.461 and got.method == "nearest cell"
    assert [(c.rmin_mm, c.ratio) for c in got.cells] == [(0.3, 2)]
    assert "a_U" in got.warning and "Rmin 0.5 mm is outside" in got.warning
    assert "Rmin 0.3 mm Rmax/Rmin 2 = 1.461" in got.warning
    assert got.as_dict()["warning"] == got.warning


def test_ratio_between_columns_is_linear_in_the_ratio(paper):
    # K_B has columns 1 and 2 (no 1.67): 0.25 mm rows 0.737 (ratio 1) and 0.970 (ratio 2)
    kb = paper.lookup("K_B", rmin=0.25e-3, ratio=1.67)
    lo, hi = (c.value for c in kb.cells)
    assert [c.ratio for c in kb.cells] == [1, 2] and kb.warning is None
    assert kb.value == pytest.approx(lo + 0.67 * (hi - lo))
    assert kb.method == "linear in Rmax/Rmin" and sum(kb.weights) == pytest.approx(1)


def test_bilinear_in_rmin_and_ratio(paper):
    # a_U at ratio 2.5: column 2 (0.15, 0.3 mm rows) and column 3 (0.2 mm exact)
    a = paper.lookup("a_U", rmin=2e-4, ratio=2.5, strength_ratio=2)
    col2 = 1.723 + (1.461 - 1.723) / 3
    col3 = next(c.value for c in a.cells if c.ratio == 3)
    assert a.value == pytest.approx(0.5 * col2 + 0.5 * col3)
    assert a.method == "bilinear in Rmin and Rmax/Rmin" and a.warning is None
    assert sum(a.weights) == pytest.approx(1)


def test_common_input_rmin_025_ratio_167_gets_a_start_with_warnings(paper):
    warned = {}
    for coef, sr in (("a_U", 2), ("b_U", 2), ("c_U", 1), ("d_U", 1), ("h_U", 1), ("h_U", 2), ("e_U", None),
                     ("K_B", None)):
        got = paper.lookup(coef, rmin=0.25e-3, ratio=1.67, strength_ratio=sr)
        assert got.value > 0
        warned[coef] = got.warning
    assert "Rmin 0.2 mm Rmax/Rmin 1.67" in warned["a_U"]  # the only 1.67 row of a_U
    assert "Rmin 0.3 mm Rmax/Rmin 1.67" in warned["c_U"]
    assert warned["h_U"] is None and warned["e_U"] is None and warned["K_B"] is None


def test_ratio_beyond_the_columns_takes_the_nearest_column(paper):
    got = paper.lookup("a_U", rmin=2e-4, ratio=1.5, strength_ratio=2)
    assert got.value == 1.932 and "Rmax/Rmin 1.5 is outside the columns (1.67, 2, 3)" in got.warning
    with pytest.raises(TableError, match=r"Rmax/Rmin 1.5 is outside the columns \(1.67, 2, 3\)"):
        paper.lookup("a_U", rmin=2e-4, ratio=1.5, strength_ratio=2, extrapolate=False)


def test_missing_strength_ratio_and_missing_coefficient(paper):
    with pytest.raises(TableError, match=r"a_U has no strength ratio 1; available: 2"):
        paper.lookup("a_U", rmin=2e-4, ratio=2, strength_ratio=1)
    with pytest.raises(TableError, match="depends on the strength ratio"):
        paper.lookup("h_U", rmin=2e-4, ratio=2)
    with pytest.raises(TableError, match=r"no coefficient 'x_U' \(it has: K_B, K_D"):
        paper.lookup("x_U", rmin=2e-4, ratio=2)


def test_folder_table_set_and_its_errors(tmp_path):
    (tmp_path / "t.csv").write_text(
        "table,coefficient,rmin_mm,ratio,value\nfit,K_E,0.1,2,1.0\nfit,K_E,0.3,2,2.0\nfit,K_E,0.5,2,\n")
    ts = load(tmp_path)
    assert ts.lookup("K_E", rmin=0.25e-3, ratio=2).value == pytest.approx(1.75)
    with pytest.raises(TableError, match="outside the rows"):
        ts.lookup("K_E", rmin=0.5e-3, ratio=2, extrapolate=False)  # the blank 0.5 cell is absent, not zero
    assert ts.lookup("K_E", rmin=0.5e-3, ratio=2).value == 2.0
    (tmp_path / "u.csv").write_text("table,coefficient,rmin_mm,ratio,value\nfit,K_E,0.1,2,3.0\n")
    with pytest.raises(TableError, match="appears twice"):
        load(tmp_path)
    with pytest.raises(TableError, match="no such folder"):
        load(tmp_path / "nope")
    (tmp_path / "u.csv").write_text("table,coefficient,value\nfit,K_E,abc\n")
    with pytest.raises(TableError, match=r"u.csv:2: not a number"):
        load(tmp_path)


def test_as_dict_carries_cells_and_weights(paper):
    d = paper.lookup("b_U", 2e-4, 2, 2).as_dict()
    assert d["query"] == {"rmin_mm": pytest.approx(0.2), "ratio": 2, "strength_ratio": 2}
    assert [c["value"] for c in d["cells"]] == [1.077, 2.19]
    assert sum(c["weight"] for c in d["cells"]) == pytest.approx(1)
    assert d["cells"][0]["source"].startswith("table 8, p. 1265")


def _fitted(folder, coefficients, profile):
    import csv

    folder.mkdir(parents=True, exist_ok=True)
    with (folder / "table99.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["table", "coefficient", "rmin_mm", "ratio", "value", "profile"])
        w.writeheader()
        for c in coefficients:
            w.writerow({"table": "99", "coefficient": c, "rmin_mm": "0.2", "ratio": "2", "value": "1",
                        "profile": profile})


def test_default_set_is_yade_only_when_every_calibration_coefficient_is_fitted_at_the_profile(tmp_path):
    from slt_cli import lookup

    folder = tmp_path / "yade"
    assert lookup.default_set("smoke", folder) == "paper"  # no folder
    _fitted(folder, lookup.CALIBRATION_COEFFICIENTS[:-1], "smoke")
    assert lookup.default_set("smoke", folder) == "paper"  # K_B missing
    _fitted(folder, lookup.CALIBRATION_COEFFICIENTS, "smoke")
    assert lookup.default_set("smoke", folder) == "yade"
    assert lookup.default_set("fast", folder) == "paper"   # fitted at smoke only
    assert lookup.default_set(None, folder) == "paper"
    assert load("auto", profile="fast").name == "paper"
