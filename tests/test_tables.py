"""Transcription checks of tables/paper against the paper's text (spot checks and internal consistency)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from slt_cli.lookup import load
from slt_cli.paths import PAPER_TABLES

CORE = ["table", "coefficient", "rmin_mm", "ratio", "strength_ratio", "strength_ratio_lo",
        "strength_ratio_hi", "equation", "plan", "value", "r2", "source"]


@pytest.fixture(scope="module")
def paper():
    return load("paper")


def cell(ts, coefficient, **keys):
    hits = [c for c in ts.cells if c.coefficient == coefficient
            and all(getattr(c, k) is not None and abs(getattr(c, k) - v) < 1e-9 for k, v in keys.items())]
    assert len(hits) == 1, (coefficient, keys, hits)
    return hits[0]


def test_every_coefficient_file_has_the_common_columns_and_a_source():
    files = sorted(PAPER_TABLES.glob("table*.csv"))
    assert [f.name for f in files] == [f"table{n:02d}.csv" for n in (4, 5, 7, 8, 9, 10, 11, 12, 13, 14)]
    for f in files:
        with f.open(newline="") as fh:
            reader = csv.DictReader(fh)
            rows = list(reader)
        assert rows, f
        if f.name != "table14.csv":
            assert reader.fieldnames == CORE, f
        for r in rows:
            assert r["source"].startswith(f"table {int(f.stem[5:])}, p. 12"), (f, r)
            assert r["value"] not in ("", "—")


@pytest.mark.parametrize("coefficient, keys, value", [
    # table 4
    ("K_B", dict(rmin_mm=0.1, ratio=1), 0.609),
    ("K_B", dict(rmin_mm=0.2, ratio=2), 0.817),
    ("K_B", dict(rmin_mm=0.4, ratio=8), 2.698),
    ("K_D", dict(rmin_mm=0.1, ratio=7), 3.894),  # the column the header misses (errata)
    ("K_D", dict(rmin_mm=0.5, ratio=2), 1.542),
    # table 5
    ("d_D", dict(rmin_mm=0.3, ratio=4), 0.26),
    ("a_D", dict(rmin_mm=0.2, ratio=4), 2.16),
    # table 8
    ("c_U", dict(rmin_mm=0.15, ratio=7, strength_ratio=1), 7.654),
    ("d_U", dict(rmin_mm=0.2, ratio=1.67, strength_ratio=0.5), 0.331),
    ("b_U", dict(rmin_mm=0.3, ratio=3, strength_ratio=2), 2.529),
    # table 9, 10
    ("K_E", dict(rmin_mm=0.15, ratio=4), 2.5885),
    ("g_U", dict(rmin_mm=0.15, ratio=5), 2.394),
    ("e_U", dict(rmin_mm=0.2, ratio=2), 0.422),
    # table 11 (shifted rows resolved: errata)
    ("h_U", dict(rmin_mm=0.2, ratio=2, strength_ratio=1), 1.871),
    ("h_U", dict(rmin_mm=0.2, ratio=2, strength_ratio=2), 1.983),
    ("h_U", dict(rmin_mm=0.15, ratio=5, strength_ratio=0.5), 2.027),
    ("h_U", dict(rmin_mm=0.4, ratio=3, strength_ratio=1), 1.698),
    # table 13
    ("c_s", dict(rmin_mm=0.2, ratio=2), 0.1074),
    # tables 7, 12 (bins)
    ("b_fc", dict(strength_ratio_lo=0.25, strength_ratio_hi=0.428), 1.7570),
    ("a_plus_b_c", dict(strength_ratio_lo=1, strength_ratio_hi=1), 0.414),
])
def test_spot_cells_match_the_paper(paper, coefficient, keys, value):
    assert cell(paper, coefficient, **keys).value == pytest.approx(value, abs=1e-9)


def test_cell_counts_per_table(paper):
    counts = {}
    for c in paper.cells:
        counts[(c.table, c.coefficient)] = counts.get((c.table, c.coefficient), 0) + 1
    assert counts[("4", "K_B")] == 56  # 7 Rmin x 8 ratios, all printed
    assert counts[("4", "K_D")] == 35  # 8+8+7+5+4+3
    assert counts[("8", "c_U")] == 22 and counts[("8", "a_U")] == 7
    assert counts[("10", "e_U")] == 24
    assert counts[("11", "h_U")] == 59


def test_table8_and_table11_agree_on_the_strength_ratio_half_models(paper):
    """The errata's argument: both tables hold sr 0.5 results for the same six models."""
    t8 = {(c.rmin_mm, c.ratio) for c in paper.cells if c.coefficient == "c_U" and c.strength_ratio == 0.5}
    t11 = {(c.rmin_mm, c.ratio) for c in paper.cells if c.coefficient == "h_U" and c.strength_ratio == 0.5}
    assert t8 == t11 and len(t8) == 6


def test_table11_strength_ratio_2_has_no_ratio_1_2(paper):
    assert not [c for c in paper.cells if c.coefficient == "h_U" and c.strength_ratio == 2 and c.ratio == 1.2]


def test_table14_errors_agree_with_values(paper):
    rows = paper.reference_rows(14)
    lab = {r["quantity"]: float(r["value"]) for r in rows if r["row"] == "sandstone"}
    assert lab == {"sigma_t": 5.99, "ucs": 64, "E": 9.195, "nu": 0.226,
                   "triaxial_peak_confining_1MPa": 71.89, "triaxial_peak_confining_6MPa": 95.45}
    checked = 0
    for r in rows:
        if r["row"] != "sandstone" and r["error_pct"]:
            expected = (float(r["value"]) / lab[r["quantity"]] - 1) * 100
            assert float(r["error_pct"]) == pytest.approx(expected, abs=0.15), r
            checked += 1
    assert checked == 4 + 4 + 6
    set3 = {r["quantity"]: float(r["value"]) for r in rows if r["row"] == "set3"
            and r["quantity"] in ("sigma_cn", "tau_cs", "kk", "E_c")}
    assert set3 == {"sigma_cn": 45, "tau_cs": 90, "kk": 2.172, "E_c": 14.165}


def test_readme_names_every_file():
    text = (PAPER_TABLES.parent / "README.md").read_text()
    for f in PAPER_TABLES.glob("*.csv"):
        assert f"paper/{f.name}" in text
