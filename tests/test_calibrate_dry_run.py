"""`slt calibrate --dry-run` (the runs it would start, their cost) and calibrate's progress bar (fake YADE)."""

from __future__ import annotations

import json

from click.testing import CliRunner

from slt_cli.cli import cli
from slt_cli.engine import costs

from fake_yade import scene
from fake_yade.fixtures import TEMPLATE_ROOT
from test_calibrate_verify import TRUTH2, synthetic_yaml


def run(*args):
    return CliRunner().invoke(cli, ["calibrate", *args, "--template-root", TEMPLATE_ROOT],
                              obj={"kinds": scene.KINDS})


def test_dry_run_lists_the_candidates_runs_and_bounds_the_rest(fake_yade, tmp_path):
    f, out = synthetic_yaml(tmp_path, TRUTH2, tolerance="1%"), tmp_path / "out"
    res = run(f, "--out", str(out), "--dry-run", "--json", "--workers", "1")
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert not fake_yade.calls() and not out.exists()  # nothing ran, nothing was written
    # 3 analytic sets x (Brazilian, UCS) on seed 1, none done
    assert [(c["set"], c["test"]) for c in d["candidates"]] == [
        (s, f"{t} seed 1") for s in ("set1", "set2", "brazilian") for t in ("brazilian", "ucs")]
    assert len({c["key"] for c in d["candidates"]}) == 6 and not any(c["done"] for c in d["candidates"])
    later = d["later"]
    assert later["iteration_runs"] == 4 and later["complete_runs"] == 2 and later["replicate_runs"] == 4
    # the loop's rule: an iteration starts only if it and the replicates fit in the budget of 30
    assert later["max_iterations"] == (30 - 6 - 4) // 4 == 5
    assert d["runs"] == {"candidates": 6, "candidates_done": 0, "at_least": 12, "likely": 12 + round(0.85 * 18),
                         "at_most": 30}
    est = d["estimate_s"]
    assert est["candidates"] < est["at_least"] < est["likely"] < est["at_most"]
    # nothing measured in a fresh folder: every cost is the profile's guess, said so
    assert {v["from"] for v in d["cost_basis"].values()} == {costs.GUESSED}
    guess = {k: costs.default_cost(k, "smoke") for k in ("brazilian", "ucs", "biaxial", "packing")}
    e = d["estimate_s"]
    packings = e["candidates"] - 3 * (guess["brazilian"] + guess["ucs"])  # one worker: the sum
    assert packings / guess["packing"] in (1, 2)  # the fake's Brazilian may share the UCS packing
    assert e["candidates"] < e["at_least"] < e["at_most"]
    text = run(f, "--out", str(out), "--dry-run", "--workers", "1").stdout
    assert "6 runs, 0 done, 6 to run" in text and "up to 5 iterations of 4 runs" in text
    assert "runs: 12 at least, 30 at most" in text and "ucs/smoke 15 s (guessed)" in text


def test_dry_run_after_the_calibration_marks_the_candidates_done_and_measures(fake_yade, tmp_path):
    f, out = synthetic_yaml(tmp_path, TRUTH2, tolerance="1%"), str(tmp_path / "out")
    assert run(f, "--out", out, "--json").exit_code == 0
    n = len(fake_yade.calls())
    d = json.loads(run(f, "--out", out, "--dry-run", "--json").stdout)
    assert len(fake_yade.calls()) == n
    assert d["runs"]["candidates_done"] == 6 and d["estimate_s"]["candidates"] == 0
    assert d["cost_basis"]["ucs/smoke"]["from"] == costs.MEASURED


def test_progress_bar_counts_distinct_runs_at_a_terminal_only(fake_yade, tmp_path, monkeypatch):
    from slt_cli import progress
    f = synthetic_yaml(tmp_path, TRUTH2, tolerance="1%")
    bars = []
    real = progress.runs_bar

    def spy(total, desc, enabled):
        bar = real(total, desc, enabled)
        bars.append((total, enabled, bar))
        return bar
    monkeypatch.setattr(progress, "runs_bar", spy)
    monkeypatch.setattr(progress, "shown", lambda as_json=False, stream=None: not as_json)  # a terminal
    res = run(f, "--out", str(tmp_path / "out"))
    assert res.exit_code == 0, res.output
    doc = json.loads((tmp_path / "out/calibrate/synthetic_rock/smoke/report.json").read_text())
    total, enabled, bar = bars[-1]
    assert total == 30 and enabled and bar.n == doc["counts"]["runs"]  # replicates re-hand seed 1: counted once
    assert "ETA" in res.stderr or "<" in res.stderr  # tqdm's bar, on stderr
    assert "slt: iteration 1 from" in res.stderr
    res = run(f, "--out", str(tmp_path / "out2"), "--json")
    assert res.exit_code == 0 and not bars[-1][1]  # --json: no bar
    json.loads(res.stdout)
