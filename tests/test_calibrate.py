"""`slt calibrate --analytic`: section 4's steps for the paper's sandstone, and bad input on the CLI."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from slt_cli.calibrate import analytic as A
from slt_cli.calibrate import paper_case
from slt_cli.cli import cli
from slt_cli.inputs import load as load_input
from slt_cli.lookup import load as load_tables
from slt_cli.paths import EXAMPLES

SANDSTONE = str(EXAMPLES / "sandstone.yaml")


def run(*args):
    return CliRunner().invoke(cli, list(args))


@pytest.fixture(scope="module")
def doc():
    res = run("calibrate", SANDSTONE, "--analytic", "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


# --- the paper's arithmetic ---------------------------------------------------------------------

def test_equations_reproduce_the_papers_steps_2_and_3():
    kk = A.kk_from_nu(0.226, (1.871 + 1.983) / 2)
    assert kk == pytest.approx(2.172, abs=5e-4)
    assert A.e_c_from_e(9.195e9, 1 / 3, 2.172, 0.422, 2.453, 2.274) == pytest.approx(14.165e9, abs=2e6)


def test_equations_of_step5_with_the_papers_coefficients():
    # eq. 12 / 13 with the paper's own estimates give 33.44 / 49.10 MPa; the paper prints 34.896 / 51.235
    assert A.sigma_cn_eq12(64e6, 1 / 3, 2.172, 1.635, 1.448) == pytest.approx(33.44e6, rel=1e-3)
    assert A.tau_cs_eq13(64e6, 1 / 3, 2.172, 3.095, 0.257) == pytest.approx(49.10e6, rel=1e-3)
    # and the paper's numbers follow with fc = 66.78 MPa in both: a common factor, not the coefficients
    assert A.sigma_cn_eq12(66.78e6, 1 / 3, 2.172, 1.635, 1.448) == pytest.approx(34.896e6, rel=1e-3)
    assert A.tau_cs_eq13(66.78e6, 1 / 3, 2.172, 3.095, 0.257) == pytest.approx(51.235e6, rel=1e-3)
    # eq. 11 round trip
    s = A.sigma_cn_eq11(5.99e6, 1 / 3, 0.817)
    assert A.sigma_t_eq11(s, 1 / 3, 0.817) == pytest.approx(5.99e6)


def test_eq19_limits_are_input_errors():
    from slt_cli.errors import InputError
    with pytest.raises(InputError, match="lab.poisson_ratio"):
        A.kk_from_nu(0.49, 2.1)  # 1 - h_U nu < 0
    with pytest.raises(InputError, match="kk = 1.000 <= 1"):
        A.sigma_cn_eq12(64e6, 1 / 3, 1.0, 1.6, 1.4)


# --- the acceptance check ---------------------------------------------------------------------

def test_sandstone_kk_and_e_c_match_the_paper(doc):
    assert doc["kk"] == pytest.approx(2.172, abs=0.002)
    assert doc["E_c"] == pytest.approx(14.165e9, abs=0.02e9)
    assert doc["mu"] == 1.7 and doc["rmin"] == pytest.approx(2e-4) and doc["ratio"] == 2
    assert doc["mode"] == "analytic" and doc["tables"] == "paper"


def test_sandstone_candidates(doc):
    c = {x["name"]: x for x in doc["candidates"]}
    assert set(c) == {"set1", "set2", "brazilian"}
    assert c["set1"]["sigma_cn"] == pytest.approx(33.43e6, rel=1e-3)  # paper 34.896 (-4.2 %, errata)
    assert c["set1"]["tau_cs"] == pytest.approx(2 * c["set1"]["sigma_cn"])
    assert c["set1"]["equation"] == "12" and c["set1"]["strength_ratio"] == 2
    assert c["set2"]["tau_cs"] == pytest.approx(45.94e6, rel=1e-3)  # paper 51.235 (errata)
    assert c["set2"]["sigma_cn"] == c["set2"]["tau_cs"] and c["set2"]["equation"] == "13"
    assert c["brazilian"]["sigma_cn"] == pytest.approx(5.99e6 * 3 / 0.817)


def test_provenance_names_the_cells(doc):
    prov = doc["provenance"]
    h = prov["kk"]["coefficients"]
    assert [v["value"] for v in h.values()] == [1.871, 1.983]
    assert all(v["cells"][0]["table"] == "11" for v in h.values())
    assert {k: v["value"] for k, v in prov["E_c"]["coefficients"].items()} == {
        "e_U": 0.422, "f_U": 2.453, "g_U": 2.274}
    a_u = prov["set1"]["coefficients"]["a_U"]
    assert a_u["method"] == "linear in Rmin"
    assert [(x["rmin_mm"], x["value"]) for x in a_u["cells"]] == [(0.15, 1.723), (0.3, 1.461)]
    assert prov["brazilian"]["coefficients"]["K_B"]["cells"][0]["source"].startswith("table 4")


def test_paper_comparison_and_notes(doc):
    rows = {r["quantity"]: r for r in doc["paper_comparison"]["rows"]}
    assert rows["kk"]["paper"] == 2.172 and abs(rows["kk"]["rel_diff"]) < 1e-3
    assert rows["set1.sigma_cn"]["paper"] == pytest.approx(34.896e6)
    assert rows["set1.sigma_cn"]["rel_diff"] == pytest.approx(-0.042, abs=0.002)
    assert rows["set3.tau_cs (judgement)"]["paper"] == pytest.approx(90e6)
    implied = doc["paper_comparison"]["implied_fc"]
    assert implied["set1"] == pytest.approx(implied["set2"], rel=1e-3)  # the common ~4.3 % factor
    assert implied["set1"] == pytest.approx(66.78e6, rel=1e-3)
    assert any("4.3%" in n for n in doc["paper_comparison"]["notes"])


def test_human_output_shows_units_and_paper_numbers():
    res = run("calibrate", SANDSTONE, "--analytic")
    assert res.exit_code == 0, res.output
    out = res.stdout
    for text in ("Rmin 0.2 mm", "kk    2.172", "14.164 GPa", "14.165 GPa", "34.896 MPa", "51.235 MPa",
                 "33.434 MPa", "-4.2%", "set3.sigma_cn (judgement)", "as if fc were 66.78 MPa"):
        assert text in out, text
    assert res.stderr == ""


def test_without_analytic_flag_the_default_mode_needs_yade(tmp_path, monkeypatch):
    # The default mode simulates (tests/test_calibrate_verify.py); without YADE it is one line, exit 3.
    monkeypatch.setenv("SLT_YADE_PYTHON", str(tmp_path / "no-such-python"))
    res = run("calibrate", SANDSTONE, "--json", "--out", str(tmp_path / "out"))
    assert res.exit_code == 3, res.output
    assert res.stderr.startswith("slt: error: interpreter") and res.stderr.count("\n") == 1
    assert res.stdout == "" and not (tmp_path / "out/runs").exists()


def test_analytic_step_is_the_start_the_command_hands_the_loop():
    start = A.calibrate_analytic(load_input(SANDSTONE), load_tables("paper"))
    assert start.kk == pytest.approx(2.172, abs=0.002)


def test_other_rock_has_no_paper_comparison(tmp_path):
    f = tmp_path / "granite.yaml"
    f.write_text("name: granite\nlab: {brazilian_tensile_strength: 8 MPa, ucs: 120 MPa, "
                 "youngs_modulus: 30 GPa, poisson_ratio: 0.2}\nparticles: {rmin: 0.15 mm, ratio: 3}\n")
    res = run("calibrate", str(f), "--analytic", "--json")
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert "paper_comparison" not in d
    assert d["kk"] == pytest.approx((1.2) / (1 - 0.2 * (1.94 + 1.983) / 2))  # h_U at 0.15 mm, ratio 3
    assert d["unavailable"] == {}  # table 8 has ratio 3 at 0.15 mm for all three branches


def test_a_start_beyond_the_tables_uses_the_nearest_cells_and_warns(tmp_path):
    f = tmp_path / "r.yaml"
    f.write_text("name: r\nlab: {brazilian_tensile_strength: 8 MPa, ucs: 120 MPa, "
                 "youngs_modulus: 30 GPa, poisson_ratio: 0.2}\nparticles: {rmin: 0.25 mm, ratio: 1.67}\n")
    d = json.loads(run("calibrate", str(f), "--analytic", "--json").stdout)
    assert d["unavailable"] == {} and {c["name"] for c in d["candidates"]} == {"set1", "set2", "brazilian"}
    # a_U, b_U have one 1.67 row (0.2 mm); c_U, d_U at strength ratio 1 start at 0.3 mm
    assert len(d["warnings"]) == 4
    assert any("a_U" in w and "Rmin 0.2 mm Rmax/Rmin 1.67" in w for w in d["warnings"])
    assert any("c_U" in w and "Rmin 0.3 mm Rmax/Rmin 1.67" in w for w in d["warnings"])
    text = run("calibrate", str(f), "--analytic").stdout
    assert text.count("warning: table 8") == 4


def test_tables_option_reads_a_folder(tmp_path):
    (tmp_path / "t.csv").write_text("table,coefficient,rmin_mm,ratio,strength_ratio,value\n"
                                    "x,h_U,0.2,2,1,2.0\nx,e_U,0.2,2,,0.4\nx,f_U,0.2,2,,2.5\n"
                                    "x,g_U,0.2,2,,2.3\nx,K_B,0.2,2,,0.8\n")
    d = json.loads(run("calibrate", SANDSTONE, "--analytic", "--json", "--tables", str(tmp_path)).stdout)
    assert d["kk"] == pytest.approx(1.226 / (1 - 2.0 * 0.226))
    assert [c["name"] for c in d["candidates"]] == ["brazilian"]


def test_tables_option_errors_are_one_line(tmp_path):
    res = run("calibrate", SANDSTONE, "--analytic", "--tables", str(tmp_path / "none"))
    assert res.exit_code == 2 and "no such folder" in res.stderr
    (tmp_path / "t.csv").write_text("table,coefficient,rmin_mm,ratio,value\nx,K_B,0.2,2,0.8\n")
    res = run("calibrate", SANDSTONE, "--analytic", "--tables", str(tmp_path))
    assert res.exit_code == 2
    assert res.stderr.strip().count("\n") == 0 and "no coefficient 'h_U'" in res.stderr


# --- bad input on the command line ---------------------------------------------------------------

GOOD = open(SANDSTONE).read()


@pytest.mark.parametrize("text, fragment", [
    (GOOD.replace("  ucs: 64 MPa", "  ucs: 64 MPa\n  colour: grey"), "lab.colour: unknown key"),
    (GOOD.replace("  ucs: 64 MPa\n", ""), "lab.ucs: missing (required)"),
    (GOOD.replace("rmin: 0.2 mm", "rmin: 0.2 MPa"), "particles.rmin: expected a length"),
    (GOOD.replace("youngs_modulus: 9.195 GPa", "youngs_modulus: 9.195 Gpa"), "lab.youngs_modulus: cannot read"),
    (GOOD.replace("poisson_ratio: 0.226", "poisson_ratio: 0.7"), "lab.poisson_ratio: must be in [0, 0.5), got 0.7"),
    (GOOD.replace("ucs: 64 MPa", "ucs: -64 MPa"), "lab.ucs: must be > 0"),
    (GOOD.replace("ratio: 2", "ratio: 0.5"), "particles.ratio: must be >= 1"),
    (GOOD.replace("  ucs: 64 MPa", "  ucs: [64 MPa"),
     f"bad.yaml:{GOOD.splitlines().index('  ucs: 64 MPa') + 2}: YAML syntax error"),  # the line after it
])
def test_bad_yaml_exits_2_with_one_line_naming_the_field(tmp_path, text, fragment):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    res = run("calibrate", str(f), "--analytic")
    assert res.exit_code == 2, res.output
    assert res.stdout == ""
    line = res.stderr.rstrip("\n")
    assert "\n" not in line and "Traceback" not in line
    assert line.startswith(f"slt: error: {f}") and fragment in line, line


def test_missing_file_exits_2(tmp_path):
    res = run("calibrate", str(tmp_path / "nope.yaml"), "--analytic")
    assert res.exit_code == 2
    assert res.stderr == f"slt: error: {tmp_path / 'nope.yaml'}: no such file\n"


def test_paper_case_recognition():
    inp = load_input(SANDSTONE)
    assert paper_case.is_paper_sandstone(inp)
    other = inp.model_copy(update={"particles": inp.particles.model_copy(update={"ratio": 3.0})})
    assert not paper_case.is_paper_sandstone(other)
