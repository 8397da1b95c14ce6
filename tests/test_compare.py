"""`slt compare LEFT RIGHT`: two small table sets side by side with table 6's ranges."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from slt_cli.cli import cli
from slt_cli import compare as cmp

HEADER = ("table,coefficient,rmin_mm,ratio,strength_ratio,strength_ratio_lo,strength_ratio_hi,"
          "equation,plan,value,r2,source")


@pytest.fixture
def sets(tmp_path):
    left, right = tmp_path / "left", tmp_path / "right"
    left.mkdir(), right.mkdir()
    (left / "table04.csv").write_text(HEADER + "\n4,K_D,0.2,1.67,,,,9,A,1.425,,p\n4,K_D,0.2,2,,,,9,A,1.622,,p\n")
    (left / "table05.csv").write_text(HEADER + "\n5,a_D,0.2,1.67,,,,9,B,1.27,0.99,p\n")
    (left / "table11.csv").write_text(HEADER + "\n11,h_U,0.2,2,1,,,19,D,1.871,,p\n")
    (left / "table14.csv").write_text("table,row,quantity,unit,value\n14,sandstone,ucs,MPa,64\n")
    (right / "table04.csv").write_text(HEADER + ",n_runs\n4,K_D,0.2,1.67,,,,9,A,1.5675,0.999,y,5\n"
                                       "4,K_D,0.3,1.67,,,,9,A,1.5,0.998,y,5\n")
    (right / "table05.csv").write_text(HEADER + ",n_runs\n5,a_D,0.2,1.67,,,,9,B,2.54,0.97,y,12\n")
    (right / "table11.csv").write_text(HEADER + ",n_runs\n11,h_U,0.2,2,1,,,19,D,1.9,0.95,y,8\n")
    (right / "table07.csv").write_text(HEADER + ",n_runs\n7,a_fc,,,,1.4,2,x,C,1.5,0.99,y,5\n")
    return left, right


def test_cells_side_by_side_with_table6(sets):
    doc = cmp.compare(*sets)
    cells = {(c["coefficient"], c["rmin_mm"], c["ratio"]): c for c in doc["cells"]}
    kd = cells[("K_D", 0.2, 1.67)]
    assert kd["left"] == 1.425 and kd["right"] == 1.5675 and kd["rel_diff"] == pytest.approx(0.1)
    assert kd["right_n_runs"] == 5 and kd["theory_lo"] is None  # table 6 has no K_D
    assert cells[("K_D", 0.2, 2.0)]["right"] is None and cells[("K_D", 0.3, 1.67)]["left"] is None
    ad = cells[("a_D", 0.2, 1.67)]
    # table 6, theta 30-45 deg: computed by slt_cli.theory (2, 2 sqrt 3) or printed (2, 3.46)
    assert (ad["theory_lo"], ad["theory_hi"]) == pytest.approx((2.0, 3.46), abs=0.005)
    assert ad["left_in_theory"] is False and ad["right_in_theory"] is True
    assert cells[("h_U", 0.2, 2.0)]["strength_ratio"] == 1.0
    summary = {s["coefficient"]: s for s in doc["summary"]}
    assert summary["K_D"]["left_cells"] == 2 and summary["K_D"]["right_cells"] == 2
    assert summary["K_D"]["common_cells"] == 1
    assert summary["a_D"]["paper_fit_lo"] == 1.26 and summary["h_U"]["theory_hi"] == pytest.approx(3.0)
    assert summary["a_D"]["printed_theory_hi"] == 3.46  # the paper's print, beside the computed 3.464
    assert summary["a_fc"]["left_cells"] == 0 and summary["a_fc"]["right_cells"] == 1
    # per coefficient: the median difference and how many cells of each side lie in table 6's range
    assert summary["K_D"]["median_diff"] == pytest.approx(0.1425)
    assert summary["a_D"]["left_in_theory"] == 0 and summary["a_D"]["right_in_theory"] == 1
    assert summary["K_D"]["left_in_theory"] is None  # table 6 has no K_D


def test_cli_text_json_and_filter(sets):
    left, right = map(str, sets)
    res = CliRunner().invoke(cli, ["compare", left, right])
    assert res.exit_code == 0, res.output
    assert "K_D" in res.output and "2–3.46" in res.output and "+10.0%" in res.output
    res = CliRunner().invoke(cli, ["compare", left, right, "--json", "--coefficient", "h_U"])
    doc = json.loads(res.output)
    assert [s["coefficient"] for s in doc["summary"]] == ["h_U"] and len(doc["cells"]) == 1
    assert doc["cells"][0]["rel_diff"] == pytest.approx(1.9 / 1.871 - 1)
    res = CliRunner().invoke(cli, ["compare", left, right, "--summary"])
    assert res.exit_code == 0 and "Rmin" not in res.output


def test_bad_input_is_one_line(sets, tmp_path):
    left, _ = map(str, sets)
    res = CliRunner().invoke(cli, ["compare", left, str(tmp_path / "nope")])
    assert res.exit_code == 2 and res.output.count("\n") == 1 and "no such folder" in res.output
    res = CliRunner().invoke(cli, ["compare", left, left, "--coefficient", "zz"])
    assert res.exit_code == 2 and "'zz'" in res.output
    (tmp_path / "empty").mkdir()
    res = CliRunner().invoke(cli, ["compare", left, str(tmp_path / "empty")])
    assert res.exit_code == 2 and "no coefficient tables" in res.output


def test_paper_tables_against_themselves():
    doc = cmp.compare("paper", "paper")
    assert doc["cells"] and all(c["rel_diff"] == 0 for c in doc["cells"] if c["rel_diff"] is not None)
    assert {"K_B", "K_D", "a_U", "h_U", "b_s"} <= {s["coefficient"] for s in doc["summary"]}
