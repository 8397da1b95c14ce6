"""`slt calibrate FILE.yaml` (default mode) with the fake YADE: candidates, adjusting, report, reruns, failures."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from slt_cli.cli import cli
from slt_cli.paths import EXAMPLES

from fake_yade import formulas, scene
from fake_yade.fixtures import TEMPLATE_ROOT, fake_yade  # noqa: F401

SANDSTONE = str(EXAMPLES / "sandstone.yaml")
# A rock whose lab values are the fake YADE's own macro laws at known micro-parameters, so the loop
# has an exact answer: sigma_cn 40 MPa, tau_cs 80 MPa (ratio 2), kk 2.172, E_c 12 GPa.
TRUTH = {"rmin": 2e-4, "ratio": 2.0, "sigma_cn": 40e6, "tau_cs": 80e6, "kk": 2.172, "E_c": 12e9, "mu": 1.7}


def synthetic_yaml(tmp_path, **options) -> str:
    t = TRUTH
    lab = {"brazilian_tensile_strength": f"{formulas.brazilian_strength(t) / 1e6!r} MPa",
           "ucs": f"{formulas.ucs_strength(t) / 1e6!r} MPa",
           "youngs_modulus": f"{formulas.young(t) / 1e9!r} GPa",
           "poisson_ratio": formulas.poisson(t),
           "triaxial": [{"confining": f"{c:g} MPa", "peak": f"{formulas.biaxial_sigma1(t, c * 1e6) / 1e6!r} MPa"}
                        for c in (1, 6)]}
    doc = {"name": "synthetic rock", "lab": lab, "particles": {"rmin": "0.2 mm", "ratio": 2},
           "options": {"profile": "smoke", **options}}
    f = tmp_path / "synthetic.yaml"
    f.write_text(json.dumps(doc))  # JSON is YAML
    return str(f)


@pytest.fixture
def fake(fake_yade):  # noqa: F811
    return fake_yade


def run(*args):
    return CliRunner().invoke(cli, ["calibrate", *args, "--template-root", TEMPLATE_ROOT],
                              obj={"kinds": scene.KINDS})


def test_default_mode_converges_on_the_fakes_known_laws(fake, tmp_path):
    f = synthetic_yaml(tmp_path, tolerance="0.001%")
    res = run(f, "--out", str(tmp_path / "out"), "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["mode"] == "verified" and doc["converged"] and doc["status"] == "ok"
    names = [t["name"] for t in doc["trials"]]
    assert names[:3] == ["set1", "set2", "brazilian"] and names[3] == "adjusted1"
    fin = doc["final"]
    assert fin["set"] == "adjusted1" and fin["within_tolerance"]
    assert fin["micro"]["sigma_cn"] == pytest.approx(40e6, rel=1e-4)
    assert fin["micro"]["tau_cs"] == pytest.approx(80e6, rel=1e-4)
    assert fin["micro"]["E_c"] == pytest.approx(12e9, rel=1e-4)
    assert doc["steps"][1]["stage"] == "choose ratio" and doc["steps"][1]["chosen"] == "set1"
    # the triaxial rows of the final set, as biaxial tests at the lab's confining stresses
    assert [x["confining"] for x in fin["triaxial"]] == [1e6, 6e6]
    for x in fin["triaxial"]:
        assert x["error"] == pytest.approx(0, abs=1e-3)
    calls = fake.calls()
    assert {c["kind"] for c in calls} == {"packing", "brazilian", "ucs", "biaxial"}
    assert len(fake.calls("ucs")) == 4 and len(fake.calls("biaxial")) == 2
    assert doc["counts"] == {"runs": 10, "launched": 10, "cached": 0, "failed": 0}
    for r in doc["runs"]:
        assert r["path"].endswith("result.h5") and r["key"] in r["path"]
    # the report folder
    rep = tmp_path / "out/calibrate/synthetic_rock"
    md = (rep / "report.md").read_text()
    js = json.loads((rep / "report.json").read_text())
    assert js["final"] == fin and js["report"]["md"] == str(rep / "report.md")
    assert (rep / "ucs_curves.png").read_bytes()[:4] == b"\x89PNG"
    for text in ("| σt/MPa | err % |", "adjusted1 (final)", "σ1 at σ3 6 MPa", "## Runs", "eq. 11",
                 "Final micro-parameters", "40 MPa", "12 GPa", "ucs_curves.png", "## Analytic start"):
        assert text in md, text
    for r in js["runs"]:
        assert f"`{r['key']}`" in md and r["path"] in md


def test_human_summary_and_rerun_without_yade(fake, tmp_path, monkeypatch):
    f = synthetic_yaml(tmp_path, tolerance="0.001%")
    res = run(f, "--out", str(tmp_path / "out"))
    assert res.exit_code == 0, res.output
    out = res.stdout
    assert "converged after 1 adjusted set" in out and "final set adjusted1" in out
    assert "report: " + str(tmp_path / "out/calibrate/synthetic_rock/report.md") in out
    assert len(out.splitlines()) <= 10
    # every run finished: a rerun reads them and needs no YADE at all
    monkeypatch.setenv("SLT_YADE_PYTHON", str(tmp_path / "no-such-python"))
    again = run(f, "--out", str(tmp_path / "out"))
    assert again.exit_code == 0, again.output
    assert "runs: 10 (0 launched, 10 reused, 0 not ok)" in again.stdout


def test_rerun_recomputes_nothing(fake, tmp_path):
    f, out = synthetic_yaml(tmp_path, tolerance="0.001%"), str(tmp_path / "out")
    first = json.loads(run(f, "--out", out, "--json").stdout)
    n = len(fake.calls())
    res = run(f, "--out", out, "--json")
    assert res.exit_code == 0, res.output
    again = json.loads(res.stdout)
    assert len(fake.calls()) == n  # not one process launched (no version probe either)
    assert again["counts"]["launched"] == 0 and again["counts"]["cached"] == first["counts"]["runs"]
    assert all(r["cached"] for r in again["runs"])
    assert again["final"] == first["final"]


def test_failing_run_is_reported_and_finished_results_are_kept(fake, tmp_path):
    fake.configure(mode="fail", kinds=["ucs"])
    f, out = synthetic_yaml(tmp_path), tmp_path / "out"
    res = run(str(f), "--out", str(out))
    assert res.exit_code == 4, res.output
    lines = res.stderr.strip().splitlines()  # progress lines, then the one error line
    err = lines[-1]
    assert [ln for ln in lines if ln.startswith("slt: error")] == [err] and "Traceback" not in res.output
    assert err.startswith("slt: error: 3 of 6 runs did not finish ok (set1 ucs: failed: diverged")
    assert "finished runs are kept" in err
    md = (out / "calibrate/synthetic_rock/report.md").read_text()
    assert "| set1 | ucs | failed |" in md and "diverged" in md
    doc = json.loads((out / "calibrate/synthetic_rock/report.json").read_text())
    assert doc["status"] == "failed" and not doc["converged"] and doc["final"] is None
    ok = [r for r in doc["runs"] if r["status"] == "ok"]
    assert {r["test"] for r in ok} == {"brazilian"} and len(ok) == 3
    assert all((tmp_path / r["path"]).exists() for r in ok)
    assert "failed   set1 ucs" in res.stdout  # the summary lists the failed runs


def test_missing_yade_is_one_line_exit_3(fake, tmp_path, monkeypatch):
    monkeypatch.setenv("SLT_YADE_PYTHON", str(tmp_path / "no-such-python"))
    res = run(synthetic_yaml(tmp_path), "--out", str(tmp_path / "out"))
    assert res.exit_code == 3, res.output
    line = res.stderr.strip().splitlines()[-1]
    assert line.startswith("slt: error: interpreter") and "SLT_YADE_PYTHON" in line
    assert "Traceback" not in res.output
    assert not (tmp_path / "out/runs").exists()


def test_sandstone_on_the_fake_stops_when_the_rule_repeats_itself(fake, tmp_path):
    # The fake's K_B (1.9) gives fc/sigma_t ~3 at ratio 2, far from the sandstone's 10.7: sigma_cn from
    # sigma_t leaves fc far off, and the next proposal is the same set, so the loop stops early.
    res = run(SANDSTONE, "--out", str(tmp_path / "out"), "--profile", "smoke", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert not doc["converged"] and "proposes adjusted1 again" in doc["stop_reason"]
    assert [t["name"] for t in doc["trials"]] == ["set1", "set2", "brazilian", "adjusted1"]
    fin = doc["final"]
    assert fin["set"] == "adjusted1" and not fin["within_tolerance"]
    assert fin["errors"]["sigma_t"] == pytest.approx(0, abs=1e-3)
    assert doc["paper"]["table14"]["set3"]["micro"]["sigma_cn"] == 45e6
    md = (tmp_path / "out/calibrate/sandstone/report.md").read_text()
    assert "paper set3" in md and "The paper's table 14" in md and "as if fc were" in md


def test_max_iter_zero_simulates_only_the_candidates(fake, tmp_path):
    res = run(synthetic_yaml(tmp_path, tolerance="0.001%"), "--out", str(tmp_path / "out"), "--max-iter", "0",
              "--json")
    doc = json.loads(res.stdout)
    assert [t["name"] for t in doc["trials"]] == ["set1", "set2", "brazilian"]
    assert "max_iter (0)" in doc["stop_reason"]


@pytest.mark.parametrize("bad, fragment", [("--tolerance=abc", "Invalid value for '--tolerance'"),
                                           ("--profile=huge", "Invalid value for '--profile'")])
def test_bad_options_are_usage_errors(fake, tmp_path, bad, fragment):
    res = run(SANDSTONE, bad)
    assert res.exit_code == 2 and fragment in res.stderr


def test_strength_target_option_reaches_the_rule(fake, tmp_path):
    res = run(SANDSTONE, "--out", str(tmp_path / "out"), "--profile", "smoke", "--max-iter", "1",
              "--strength-target", "fc", "--json")
    doc = json.loads(res.stdout)
    assert doc["settings"]["strength_target"] == "fc"
    # base: brazilian (ratio 2, closest overall); fc x 64/42.1 takes its sigma_cn to set1's, which the
    # fake's eq. 12 puts on the lab's fc already: the rule proposes set1 again and stops there
    assert [t["name"] for t in doc["trials"]] == ["set1", "set2", "brazilian"]
    assert "proposes set1 again" in doc["stop_reason"]
    assert doc["trials"][0]["errors"]["fc"] == pytest.approx(0, abs=1e-3)
    assert doc["final"]["set"] == "brazilian"  # not converged: the smallest worst error of sigma_t, fc, E
