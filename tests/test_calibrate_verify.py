"""`slt calibrate FILE.yaml` (default mode) with the fake YADE: candidates, solver, seeds, report, reruns, failures."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from slt_cli.cli import cli
from slt_cli.paths import EXAMPLES

from fake_yade import formulas, scene
from fake_yade.fixtures import TEMPLATE_ROOT

SANDSTONE = str(EXAMPLES / "sandstone.yaml")
# A rock whose lab values are the fake YADE's own macro laws at known micro-parameters, so the loop
# has an exact answer: sigma_cn 40 MPa, tau_cs 80 MPa (ratio 2), kk 2.172, E_c 12 GPa.
TRUTH = {"rmin": 2e-4, "ratio": 2.0, "sigma_cn": 40e6, "tau_cs": 80e6, "kk": 2.172, "E_c": 12e9, "mu": 1.7}


# Off the analytic sets (another strength ratio, E_c, mu): the solver has to iterate.
TRUTH2 = {**TRUTH, "sigma_cn": 30e6, "tau_cs": 45e6, "E_c": 15e9, "mu": 1.0}


def synthetic_yaml(tmp_path, truth=None, **options) -> str:
    t = truth or TRUTH
    lab = {"brazilian_tensile_strength": f"{formulas.brazilian_strength(t) / 1e6!r} MPa",
           "ucs": f"{formulas.ucs_strength(t) / 1e6!r} MPa",
           "youngs_modulus": f"{formulas.young(t) / 1e9!r} GPa",
           "poisson_ratio": formulas.poisson(t),
           "triaxial": [{"confining": f"{c:g} MPa", "peak": f"{formulas.biaxial_sigma1(t, c * 1e6) / 1e6!r} MPa"}
                        for c in (1, 6)]}
    doc = {"name": "synthetic rock", "lab": lab, "particles": {"rmin": "0.2 mm", "ratio": 2},
           "options": {"profile": "smoke", "tables": "paper", **options}}  # not auto: tables/yade is smoke
    f = tmp_path / "synthetic.yaml"
    f.write_text(json.dumps(doc))  # JSON is YAML
    return str(f)


@pytest.fixture
def fake(fake_yade):
    return fake_yade


@pytest.fixture
def paper_laws(monkeypatch, tmp_path):
    """The fake's laws are the paper's (eq. 11: sigma_t follows sigma_cn alone), not YADE's measured fc and
    sigma_t against the strength ratio (tables/yade/reach/strength_ratio.csv): a round trip that must meet
    them within 1 % goes without that relation (tests/test_calibrate_solver.py runs the loop with it)."""
    from slt_cli.calibrate import reach
    monkeypatch.setattr(reach, "RATIO_CURVE", tmp_path / "no-relation.csv")


def run(*args):
    return CliRunner().invoke(cli, ["calibrate", *args, "--template-root", TEMPLATE_ROOT],
                              obj={"kinds": scene.KINDS})


def _report_dir(tmp_path, name="synthetic_rock", profile="smoke"):
    return tmp_path / "out/calibrate" / name / profile


def test_default_mode_converges_on_the_fakes_known_laws(fake, paper_laws, tmp_path):
    f = synthetic_yaml(tmp_path, TRUTH2, tolerance="1%")
    res = run(f, "--out", str(tmp_path / "out"), "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["mode"] == "verified" and doc["converged"] and doc["status"] == "ok", json.dumps(
        [(t["name"], t["micro"], t["errors"]) for t in doc["trials"]] + [doc["iterations"]], indent=1)
    names = [t["name"] for t in doc["trials"]]
    assert names[:3] == ["set1", "set2", "brazilian"] and names[3] == "iter1"
    fin = doc["final"]
    assert fin["within_tolerance"] and fin["seeds"] == [1, 2] and fin["set"].startswith("iter")
    for k in ("sigma_cn", "E_c", "kk"):
        assert fin["micro"][k] == pytest.approx(TRUTH2[k], rel=0.03), k
    assert set(doc["targets"]) == {"E", "nu", "fc", "triaxial@1MPa", "triaxial@6MPa", "sigma_t"}
    for name, t in doc["targets"].items():
        assert t["met"] and abs(t["error"]) <= 0.01 and t["why"] == "within ±1%", name
        assert t["spread"] == 0  # the fake has no seed scatter
    assert [x["confining"] for x in fin["triaxial"]] == [1e6, 6e6]
    for x in fin["triaxial"]:
        assert abs(x["error"]) <= 0.01
    c = doc["counts"]
    assert c["runs"] <= 30 and c["runs"] == c["launched"] and c["budget"] == 30
    calls = fake.calls()
    assert {x["kind"] for x in calls} == {"packing", "brazilian", "ucs", "biaxial"}
    assert len(fake.calls("ucs")) + len(fake.calls("brazilian")) + len(fake.calls("biaxial")) == c["runs"]
    assert {r["seed"] for r in doc["runs"] if r["kind"] == "ucs"} == {1, 2}
    for r in doc["runs"]:
        assert r["path"].endswith("result.h5") and r["key"] in r["path"]
    # the report folder, keyed by profile
    rep = _report_dir(tmp_path)
    md = (rep / "report.md").read_text()
    js = json.loads((rep / "report.json").read_text())
    assert js["final"] == fin and js["report"]["md"] == str(rep / "report.md")
    assert (rep / "ucs_curves.png").read_bytes()[:4] == b"\x89PNG"
    assert not (rep / "tradeoff.png").exists()  # nothing was given up
    # the envelope, the final set's curves, and a crack pattern per test of the final set (its first seed)
    cracks = ["crack_brazilian.png", "crack_ucs.png", "crack_biaxial_1MPa.png", "crack_biaxial_6MPa.png"]
    for name in ["envelope.png", "final_curves.png", *cracks]:
        assert (rep / name).read_bytes()[:4] == b"\x89PNG", name
    assert sorted(js["crack_figures"].values()) == sorted(cracks) and all(k.endswith("seed 1") for k in js["crack_figures"])
    summary, appendix = md.split("## Appendix: runs")
    assert md.startswith("# Calibration of synthetic rock") and "## Summary" in summary.split("## Solver path")[0]
    # the verdict and the next step come first, before any table
    head = md.split("## Summary")[0]
    assert head.splitlines()[2] == "## Verdict", head
    assert "**All 6 targets met within ±1% (the mean of seeds 1, 2), set iter" in head
    assert "- **Next step**: this smoke profile only checks the pipeline" in head
    assert "`slt calibrate synthetic.yaml --profile fast`" in head.replace("\n  ", " ")  # no path before the appendix
    assert js["verdict"]["met"] == 6 and js["verdict"]["missed"] == {}
    # the fake's specimens hold 100 disks, under smoke's 200: said, once per test, in report.md too
    assert js["sanity"] == ["the final set's specimens hold fewer disks than the smoke profile's 200: brazilian 100 "
                            "(10 × 10 mm), ucs 100 (10 × 10 mm), biaxial 100 (12 × 24 mm); their values scatter more "
                            "than the profile assumes"]
    assert "- **Check**: the final set's specimens hold fewer disks than the smoke profile's 200" in head
    for text in ("![Strength envelope](envelope.png)", "](crack_ucs.png)", "](final_curves.png)",
                 "**Final micro-parameters**", "| target | lab | simulated (mean of seeds 1, 2) | error | met |",
                 "| set | values of | E |", "| iter1 | seed 1 |", "| E | ",
                 "σ1 peak at σ3 6 MPa", "Profile** `smoke`", "UCS 10 × 10 mm", "disks", "slt 0.1.0",
                 "CJGE20231229", "CITATION.cff", "## Solver path", "iter1", "## Analytic start"):
        assert text in summary, text
    for r in js["runs"]:
        assert r["key"] not in summary and str(tmp_path) not in summary
        assert f"`{r['key']}`" in appendix and r["path"] in appendix
    widest = max(line.count("|") - 1 for line in md.splitlines() if line.startswith("|"))
    assert widest <= 11


def test_human_summary_and_rerun_without_yade(fake, paper_laws, tmp_path, monkeypatch):
    f = synthetic_yaml(tmp_path, TRUTH2, tolerance="1%")
    res = run(f, "--out", str(tmp_path / "out"))
    assert res.exit_code == 0, res.output
    out = res.stdout
    assert out.startswith("synthetic rock (profile smoke, ")
    assert "solver iteration(s)): all 6 targets met within ±1% (the mean of seeds 1, 2), set iter" in " ".join(out.split())
    assert "next: this smoke profile only checks the pipeline" in out and "final set iter" in out
    assert f"`slt calibrate {f} --profile fast`" in " ".join(out.split())  # the path as given, to paste
    assert "check: the final set's specimens hold fewer disks than the smoke profile's 200" in out
    assert "…" not in out and "..." not in out
    assert "E    " in out and "yes" in out and "bond range 0" in out
    assert "report: " + str(_report_dir(tmp_path) / "report.md") in out
    assert len(out.splitlines()) <= 18  # the verdict, 7 target rows, next step, one sanity note
    n = json.loads((_report_dir(tmp_path) / "report.json").read_text())["counts"]["runs"]
    # every run finished: a rerun reads them and needs no YADE at all
    monkeypatch.setenv("SLT_YADE_PYTHON", str(tmp_path / "no-such-python"))
    again = run(f, "--out", str(tmp_path / "out"))
    assert again.exit_code == 0, again.output
    assert f"runs: {n} of a budget of 30 (0 launched, {n} reused, 0 not ok)" in again.stdout


def test_rerun_recomputes_nothing(fake, tmp_path):
    f, out = synthetic_yaml(tmp_path, TRUTH2, tolerance="1%"), str(tmp_path / "out")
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
    assert err.startswith("slt: error: 3 of 6 runs did not finish ok (set1 ucs seed 1: failed: diverged")
    assert "finished runs are kept" in err
    md = (_report_dir(tmp_path)/ "report.md").read_text()
    assert "| set1 | ucs seed 1 | failed |" in md and "diverged" in md
    doc = json.loads((_report_dir(tmp_path) / "report.json").read_text())
    assert doc["status"] == "failed" and not doc["converged"] and doc["final"] is None
    ok = [r for r in doc["runs"] if r["status"] == "ok"]
    assert {r["test"] for r in ok} == {"brazilian seed 1"} and len(ok) == 3
    assert all((tmp_path / r["path"]).exists() for r in ok)
    assert "failed   set1 ucs seed 1" in res.stdout  # the summary lists the failed runs


def test_missing_yade_is_one_line_exit_3(fake, tmp_path, monkeypatch):
    monkeypatch.setenv("SLT_YADE_PYTHON", str(tmp_path / "no-such-python"))
    res = run(synthetic_yaml(tmp_path), "--out", str(tmp_path / "out"))
    assert res.exit_code == 3, res.output
    line = res.stderr.strip().splitlines()[-1]
    assert line.startswith("slt: error: interpreter") and "SLT_YADE_PYTHON" in line
    assert "Traceback" not in res.output
    assert not (tmp_path / "out/runs").exists()


def test_sandstone_on_the_fake_gives_up_sigma_t_and_meets_the_rest(fake, tmp_path):
    # The fake's K_B (1.9) gives fc/sigma_t ~3 at ratio 2, far from the sandstone's 10.7 at any strength
    # ratio: sigma_t (last in the priority) is given up, the others are met, the report says why.
    res = run(SANDSTONE, "--out", str(tmp_path / "out"), "--profile", "smoke", "--bond-range", "0", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert not doc["converged"]
    t = doc["targets"]
    assert t["sigma_t"]["given_up"] and not t["sigma_t"]["met"] and t["sigma_t"]["error"] > 1
    assert "out of reach" in t["sigma_t"]["why"] and "fc/sigma_t" in t["sigma_t"]["why"]
    for name in ("E", "nu", "fc"):
        assert t[name]["met"], (name, t[name])
    assert doc["fc_over_sigma_t"]["lab"] == pytest.approx(64 / 5.99)
    assert doc["fc_over_sigma_t"]["measured_range"][1] < 5
    assert doc["counts"]["runs"] <= 30
    assert doc["paper"]["table14"]["set3"]["micro"]["sigma_cn"] == 45e6
    rep = _report_dir(tmp_path, "sandstone")
    md = (rep / "report.md").read_text()
    assert "paper set3" in md and "The paper's table 14" in md and "no (given up)" in md
    assert (rep / "tradeoff.png").read_bytes()[:4] == b"\x89PNG" and "![Trade-off](tradeoff.png)" in md


def test_max_iter_zero_simulates_the_candidates_and_checks_the_best(fake, tmp_path):
    res = run(synthetic_yaml(tmp_path, tolerance="0.001%"), "--out", str(tmp_path / "out"), "--max-iter", "0",
              "--json")
    doc = json.loads(res.stdout)
    assert [t["name"] for t in doc["trials"]] == ["set1", "set2", "brazilian"]
    assert "max_iter (0)" in doc["stop_reason"]
    fin = doc["final"]
    assert fin["seeds"] == [1, 2] and all(x["sigma1_peak"] for x in fin["triaxial"])


def test_budget_and_restricted_targets(fake, tmp_path):
    f = synthetic_yaml(tmp_path, tolerance="0.001%", targets=["E", "fc"])
    doc = json.loads(run(f, "--out", str(tmp_path / "out"), "--max-runs", "9", "--json").stdout)
    assert set(doc["targets"]) == {"E", "fc"}
    assert doc["counts"]["runs"] <= 9 and "run budget (9)" in doc["stop_reason"]
    assert not fake.calls("brazilian") and not fake.calls("biaxial")  # what no target needs is not run


@pytest.mark.parametrize("bad, fragment", [("--tolerance=abc", "Invalid value for '--tolerance'"),
                                           ("--profile=huge", "Invalid value for '--profile'"),
                                           ("--bond-range=2.5", "must be within [0, 2]"),
                                           ("--bond-range=x", "Invalid value for '--bond-range'")])
def test_bad_options_are_usage_errors(fake, tmp_path, bad, fragment):
    res = run(SANDSTONE, bad)
    assert res.exit_code == 2 and fragment in res.stderr


def test_bond_range_enters_the_run_keys(fake, tmp_path):
    res = run(synthetic_yaml(tmp_path), "--out", str(tmp_path / "out"), "--bond-range", "0.3", "--max-iter", "0",
              "--seeds", "1", "--json")
    doc = json.loads(res.stdout)
    assert doc["settings"]["bond_range"] == 0.3 and doc["final"]["micro"]["bond_range"] == 0.3
    import h5py
    specs = []
    for r in doc["runs"]:
        with h5py.File(r["path"], "r") as h5:
            specs.append(json.loads(h5.attrs["spec"]))
    assert specs and all(sp["micro"]["bond_range"] == 0.3 and sp["scene"]["bond_gap"] == 0.3 for sp in specs)
    plain = json.loads(run(synthetic_yaml(tmp_path), "--out", str(tmp_path / "out"), "--max-iter", "0",
                           "--seeds", "1", "--json").stdout)
    assert not {r["key"] for r in plain["runs"]} & {r["key"] for r in doc["runs"]}


def test_cohesion_and_friction_angle_are_targets_judged_on_the_biaxial_peaks(fake, tmp_path):
    import math
    t = TRUTH2
    phi = math.atan(formulas.friction(t))
    n_phi = math.tan(math.pi / 4 + phi / 2) ** 2
    c = formulas.ucs_strength(t) / (2 * math.sqrt(n_phi))  # the fake's peaks: sigma1 = fc + N_phi sigma3
    f = synthetic_yaml(tmp_path, TRUTH2, tolerance="2%", targets=["E", "nu", "fc", "c", "phi"])
    doc_in = json.loads(open(f).read())
    doc_in["lab"].update(cohesion=f"{c / 1e6!r} MPa", friction_angle=math.degrees(phi))
    open(f, "w").write(json.dumps(doc_in))
    res = run(f, "--out", str(tmp_path / "out"), "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert list(doc["targets"]) == ["E", "nu", "fc", "c", "phi"]
    assert doc["converged"], ({n: x["error"] for n, x in doc["targets"].items()}, doc["stop_reason"],
                              [(t["name"], t["errors"]) for t in doc["trials"]])
    assert doc["targets"]["phi"]["lab"] == pytest.approx(phi) and doc["targets"]["c"]["met"]
    md = (_report_dir(tmp_path) / "report.md").read_text()
    assert "φ (biaxial)" in md and f"{math.degrees(phi):.1f}°" in md
    assert fake.calls("biaxial")  # c and phi need the biaxial tests although the peaks are no target
