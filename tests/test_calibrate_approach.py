"""Multi-fidelity calibration (calibrate/approach.py) with the fake YADE: iterate at smoke with its bias to
fast applied, check and finish at fast."""

from __future__ import annotations

import json
import math

import pytest

from slt_cli.calibrate import approach as A
from test_calibrate_verify import TRUTH2, run, synthetic_yaml

PRIOR = A.prior_bias("smoke", "fast")
# the fake's smoke specimens as much stronger and stiffer than its fast ones as the measured prior says
AS_MEASURED = {"smoke": {"fc": 1 / PRIOR["fc"][0], "E": 1 / PRIOR["E"][0], "nu": 1 / PRIOR["nu"][0]}}


@pytest.fixture
def fake(fake_yade):
    return fake_yade


def test_the_prior_is_the_measured_plan_c_pairs():
    # docs/yade-tables.md, "Smoke → fast bias": fc 0.880, E 0.892, nu 1.093 run by run
    assert PRIOR["fc"][0] == pytest.approx(0.880, abs=0.002)
    assert PRIOR["E"][0] == pytest.approx(0.892, abs=0.002)
    assert PRIOR["nu"][0] == pytest.approx(1.093, abs=0.002)
    assert "sigma_t" not in PRIOR and A.prior_bias("fast", "paper") == {}
    assert A.approach_profile("auto", "fast") == "smoke" and A.approach_profile("auto", "smoke") is None
    assert A.approach_profile("none", "fast") is None and A.approach_profile("smoke", "paper") == "smoke"


def calibrate(tmp_path, *args, **options):
    """A fast calibration of TRUTH2, with the approach (opt-in) unless args choose."""
    args = args if "--approach" in args else ("--approach", "auto", *args)
    res = run(synthetic_yaml(tmp_path, TRUTH2, profile="fast", **options), "--out", str(tmp_path / "out"),
              "--json", *args)
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


@pytest.mark.parametrize("bias, fast_at_most", [(AS_MEASURED, 8), ({}, 12)])
def test_the_approach_iterates_at_smoke_and_finishes_at_fast(fake, tmp_path, bias, fast_at_most):
    """With the prior right, the approach's set meets every target at fast at once (8 fast runs: one set on
    two seeds); with the fake unbiased (the prior 12% off in fc), one correction round at smoke fixes it."""
    fake.configure(bias=bias, modelled=True)
    doc = calibrate(tmp_path)
    by = doc["counts"]["by_profile"]
    print(f"\nruns by profile: {by}; bias {doc['approach']['bias']['factors']}")
    assert doc["converged"] and doc["final"]["seeds"] == [1, 2]
    for name, t in doc["targets"].items():
        assert t["met"], (name, t)
    assert set(by) == {"smoke", "fast"} and by["fast"]["runs"] <= fast_at_most
    from slt_cli.calibrate.summary import runs_text  # each profile against its own budget
    assert runs_text(doc) == (f"{doc['counts']['runs']}: " + ", ".join(
        f"{by[p]['runs']} at {p} (budget {40 if p == 'smoke' else 30})" for p in by))
    assert by["smoke"]["runs"] + by["fast"]["runs"] == doc["counts"]["runs"]
    assert {r["profile"] for r in doc["runs"]} == {"smoke", "fast"}
    assert all(r["profile"] == "fast" for t in doc["trials"] for r in t["runs"].values())
    assert all(r["profile"] == "smoke" for t in doc["approach"]["trials"] for r in t["runs"].values())
    assert len([c for c in fake.calls() if c["kind"] != "packing"]) == doc["counts"]["runs"]
    # the bias the pairs measured is the fake's own (1 / its smoke factors)
    got = doc["approach"]["bias"]["factors"]
    for q in ("fc", "E", "nu"):
        assert got[q] == pytest.approx(1 / bias.get("smoke", {}).get(q, 1.0), rel=1e-6), q
    # the cost model's seconds: the smoke runs, more of them, cost far less than the fast ones
    assert by["smoke"]["runs"] > by["fast"]["runs"] and by["smoke"]["seconds"] < 0.25 * by["fast"]["seconds"]


def test_no_approach_is_the_plain_loop_at_the_target_profile(fake, tmp_path):
    doc = calibrate(tmp_path, "--approach", "none")
    assert set(doc["counts"]["by_profile"]) == {"fast"} and "approach" not in doc
    assert doc["settings"]["approach"] is None


def test_an_approach_option_is_checked(fake, tmp_path):
    res = run(synthetic_yaml(tmp_path, TRUTH2, profile="fast", approach="tiny"), "--out", str(tmp_path / "o"))
    assert res.exit_code == 2 and "approach" in res.output and "Traceback" not in res.output


def test_the_dry_run_of_an_approach_lists_the_cheap_candidates_and_bounds_both_profiles(fake, tmp_path):
    # the dry run's candidates are the runs the approach starts with, and its bounds hold what it ran
    fake.configure(bias={}, modelled=True)
    f, out = synthetic_yaml(tmp_path, TRUTH2, profile="fast"), str(tmp_path / "out")
    res = run(f, "--out", out, "--approach", "smoke", "--dry-run", "--json")
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert not fake.calls() and d["approach"]["profile"] == "smoke"
    assert all(c["set"].startswith("smoke:") for c in d["candidates"])
    runs = d["runs"]
    assert runs["at_least_by_profile"] == {"smoke": 6, "fast": 8}
    assert runs["at_most_by_profile"]["fast"] <= 30
    doc = json.loads(run(f, "--out", out, "--approach", "smoke", "--json").stdout)
    launched = [c for c in fake.calls() if c["kind"] != "packing"]
    assert all(any(f"/{c['key']}/" in r["output"] for r in launched) for c in d["candidates"])
    by = doc["counts"]["by_profile"]
    for p in ("smoke", "fast"):
        assert runs["at_least_by_profile"][p] <= by[p]["runs"] <= runs["at_most_by_profile"][p], p
    text = run(f, "--out", out, "--approach", "smoke", "--dry-run").stdout
    assert "the loop at smoke aiming at lab / the measured bias" in text and "6 runs, 6 done" in text


def test_the_first_approach_leaves_the_cheap_runs_of_a_correction_round(monkeypatch):
    # the sandstone with a bond range spent its whole smoke budget before the first check at fast, so the
    # correction the check called for had no runs left
    from types import SimpleNamespace as NS

    from slt_cli.calibrate.loop import LoopResult
    budgets = []

    def loop(*args, budget, **kw):
        budgets.append(budget)
        return LoopResult(None, False, "stub", 0, 0)
    monkeypatch.setattr(A, "run_loop", loop)
    cost = lambda full, n: n * (4 if full else 2)  # noqa: E731 - one set's runs: 4 on a seed
    solver = NS(targets=[], given_up={}, final=lambda **kw: None)
    A.run_approach(solver, solver, A.Bias(), [], cheap_many=None, fine_many=None, seeds=(1, 2), max_iter=8,
                   budget=30, cheap_budget=40, cost_cheap=cost, cost_fine=cost)
    assert budgets == [40 - (2 * 4 + 4)]
    A.run_approach(solver, solver, A.Bias(), [], cheap_many=None, fine_many=None, seeds=(1, 2), max_iter=8,
                   budget=30, cheap_budget=16, cost_cheap=cost, cost_fine=cost)
    assert budgets[-1] == 8  # never below half the budget
