"""`slt theory` through Click's CliRunner on the real command group."""

import json

import pytest
from click.testing import CliRunner

from slt_cli.cli import cli


def _run(*args):
    return CliRunner().invoke(cli, ["theory", *args])


@pytest.mark.parametrize("theta,a_s,a_n", [("30", 6.33, 1.15), ("45", 4.60, 1.50)])
def test_acceptance_a_s_a_n(theta, a_s, a_n):
    res = _run("--theta", theta, "--kk", "3.5", "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert round(out["a_s"], 2) == a_s
    assert round(out["a_n"], 2) == a_n


def test_json_keys_and_b_s_c_s_d_s_ranges():
    lo = json.loads(_run("--theta", "30", "--kk", "3.5", "--json").output)
    hi = json.loads(_run("--theta", "45", "--kk", "3.5", "--json").output)
    for key in ("m", "n", "RR", "a_D", "b_D", "c_D", "d_D", "a_U", "b_U", "Ex_over_Ec", "Ey_over_Ec",
                "nu_yx", "nu_xy", "a_n", "a_s", "b_s", "c_s", "d_s"):
        assert isinstance(lo[key], float), key
    assert (round(lo["b_s"], 3), round(hi["b_s"], 3)) == (0.122, 0.144)
    assert (round(lo["c_s"], 3), round(hi["c_s"], 2)) == (-1.518, -0.77)
    assert round(lo["d_s"], 3) == 0.214 and abs(hi["d_s"] - 0.227) < 1.5e-3
    assert lo["RR"] == pytest.approx(1 / 2.67)  # default --ratio 1.67
    assert lo["solver"]["Ey_over_Ec"] == pytest.approx(lo["Ey_over_Ec"], rel=1e-12)
    assert "failure_modes" not in lo


def test_strength_ratio_adds_failure_modes():
    res = _run("--theta", "35", "--kk", "3.5", "--ratio", "2", "--strength-ratio", "2", "--json")
    out = json.loads(res.output)
    rows = out["failure_modes"]
    assert [r["row"] for r in rows] == [1, 2, 3, 4, 5]
    assert rows[3]["mode"] == "compression-induced shear" and rows[3]["criterion"] is None
    for r in rows:
        assert r["solver_strength_over_sigma_cn"] == pytest.approx(r["strength_over_sigma_cn"], rel=1e-9)


def test_readable_table():
    res = _run("--theta", "30", "--kk", "3.5", "--strength-ratio", "0.1")
    assert res.exit_code == 0
    assert "a_s" in res.output and "6.328" in res.output
    assert "tension-induced shear" in res.output


def test_table6_listing():
    res = _run("--table6")
    assert res.exit_code == 0
    lines = {ln.split()[0]: ln for ln in res.output.splitlines()[2:]}
    assert "2.000-3.464" in lines["a_D"] and "1.26-2.16" in lines["a_D"]
    assert set(lines) == {"a_D", "b_D", "c_D", "d_D", "a_U", "b_U", "c_U", "d_U", "e_U", "f_U", "g_U", "h_U"}
    js = json.loads(_run("--table6", "--json").output)
    assert js["h_U"]["computed"] == pytest.approx([1.0, 3.0])


@pytest.mark.parametrize("args", [["--theta", "90", "--kk", "3.5"], ["--theta", "0", "--kk", "3.5"],
                                  ["--theta", "30", "--kk", "0"], ["--theta", "30", "--kk", "-2"],
                                  ["--kk", "3.5"]])
def test_bad_input_is_one_line_exit_2(args):
    res = _run(*args)
    assert res.exit_code == 2
    err = res.stderr if hasattr(res, "stderr") and res.stderr else res.output
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("slt: error:")
