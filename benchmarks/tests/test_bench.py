"""benchmarks/: the extrapolation arithmetic and the markdown writer (no YADE, no timing)."""

import math

import pytest

from benchmarks import report
from slt_cli.engine import costs as extrapolate
from slt_cli.units import fmt_duration


def test_work_units_scale_with_disks_and_length_over_rmin():
    base = extrapolate.work_units(1000, 0.025, 2e-4)
    assert extrapolate.work_units(2000, 0.025, 2e-4) == pytest.approx(2 * base)
    # half the radius: the same specimen holds 4x the disks and takes 2x the steps
    assert extrapolate.work_units(4000, 0.025, 1e-4) == pytest.approx(8 * base)
    with pytest.raises(ValueError):
        extrapolate.work_units(0, 0.025, 2e-4)


def test_scaled_cost_is_proportional():
    assert extrapolate.scaled_cost(60.0, 1e5, 3e5) == pytest.approx(180.0)


def test_power_law_recovers_exponent_and_prefactor():
    pts = [(n, 2e-3 * n ** 1.4) for n in (300, 1800, 9000)]
    a, p = extrapolate.power_law(pts)
    assert p == pytest.approx(1.4, rel=1e-9)
    assert a == pytest.approx(2e-3, rel=1e-9)
    assert extrapolate.power_law_cost(a, p, 5000) == pytest.approx(2e-3 * 5000 ** 1.4)


def test_power_law_one_point_is_linear_and_no_point_is_an_error():
    a, p = extrapolate.power_law([(500, 5.0)])
    assert p == 1.0 and a == pytest.approx(0.01)
    a, p = extrapolate.power_law([(500, 4.0), (500, 6.0)])  # same N: averaged (geometric mean)
    assert p == 1.0 and extrapolate.power_law_cost(a, p, 500) == pytest.approx(math.sqrt(24.0))
    with pytest.raises(ValueError):
        extrapolate.power_law([])


def test_plan_estimate_packings_first_then_tests_and_never_below_the_longest_run():
    assert extrapolate.plan_seconds([10, 20, 30], [4], 2) == pytest.approx(4 + 30)
    assert extrapolate.plan_seconds([100, 1, 1], [], 2) == pytest.approx(100.0)
    assert extrapolate.plan_seconds([], [], 2) == 0.0
    with pytest.raises(ValueError):
        extrapolate.plan_seconds([1], [], 0)


@pytest.mark.parametrize("sec, text", [(5.04, "5 s"), (42, "42 s"), (300, "5 min"), (1380, "23 min"),
                                       (7200, "2.0 h"), (4 * 86400, "4.0 d"), (None, "n/a")])
def test_fmt_duration(sec, text):
    assert fmt_duration(sec) == text


def _data(stale=False):
    run = {"key": "r1", "kind": "ucs", "status": "ok", "cached": False, "n_disks": 1791, "steps": 18000,
           "wall_script_s": 80.0, "wall_process_s": 82.5, "cpu_s": 61.25, "max_rss_mb": 150.0,
           "template_hash": "old" if stale else "h-ucs",
           "macro": {"fc": 31.4e6, "E": 6.02e9, "nu": 0.214}}
    cached = {"key": "r2", "kind": "tension", "status": "ok", "cached": True, "n_disks": 900, "steps": 5000,
              "wall_script_s": 30.0, "cpu_s": None, "template_hash": "h-tension"}
    pack = {"key": "p1", "kind": "packing", "status": "ok", "cached": False, "n_disks": 1791,
            "wall_script_s": 12.0, "cpu_s": 11.5, "template_hash": "h-packing"}
    return {
        "machine": {"nproc": 2, "cpu": "Test CPU", "memory_gb": 23.4, "date": "2026-12-14 17:00 UTC",
                    "commit": "none (no commit yet)", "versions": {"yade": "2023.02a", "h5py": "3.7"},
                    "loadavg": [4.5, 4, 3]},
        "conditions": {"notes": ["shared CPU"], "niceness": 10, "end_loadavg": [3.0, 3, 3]},
        "runs": {"r1": run, "r2": cached, "p1": pack},
        "kinds": {"fast": {"ucs": {"run": "r1", "packing": "p1"}, "tension": {"run": "r2", "packing": None}}},
        "model_check": [{"kind": "ucs", "smoke_s": 4.0, "predicted_fast_s": 50.0, "measured_fast_s": 61.25,
                         "basis": "cpu", "ratio": 1.225}],
        "extrapolation": {"workers": 2, "refs": {"ucs": {"cost": 61.25, "basis": "cpu"}},
                          "packing_law": [1e-3, 1.25], "packing_points": [[1791, 11.5]],
                          "plans": [{"plan": "C", "kinds": {"ucs": 30}, "runs": 30, "packings": 1,
                                     "tests_s": 1837.5, "packings_s": 11.5, "estimate_s": 924.5,
                                     "naive_s": 918.75, "max_units_ratio": 1.0, "complete": True},
                                    {"plan": "A", "kinds": {"tension": 280}, "runs": 280, "packings": 56,
                                     "tests_s": None, "packings_s": 88.0, "estimate_s": None, "naive_s": None,
                                     "max_units_ratio": None, "complete": False}],
                          "total_s": None},
        "plans": {"C": {"runs": 30, "fresh": 30, "cached": 0, "statuses": {"ok": 30}, "wall_s": 1500.0,
                        "cpu_s": 2400.0, "workers": 2, "measured_at": "2026-12-14T17:40:00Z"}},
        "accuracy": [{"profile": "fast", "seed": 1, "rate_factor": 1.0, "run": "r1", "packing": "p1"}],
        "current_templates": {"ucs.py.j2": "h-ucs", "tension.py.j2": "h-tension", "packing.py.j2": "h-packing"},
        "bench_dir": "/tmp/bench",
    }


def test_markdown_marks_measured_and_extrapolated_numbers():
    text = report.markdown(_data())
    assert text.startswith("# Benchmarks")
    assert "2 CPUs (Test CPU)" in text and "YADE 2023.02a" in text and "shared CPU" in text
    assert "Cost of one run per test kind (measured)" in text
    assert "| fast | ucs | ok | 1791 | 18000 | 80.0 | 82.5 | 61.2 | 0.74 | 150 |" in text
    # a run found finished is not presented as timed
    assert "| fast | tension | ok | 900 | 5000 | 30.0 | cached | not timed |" in text
    assert "at the fast profile on 2 workers (extrapolated)" in text
    assert "| C | 30 ucs | 30 | 1 | 31 min | 12 s | 15 min | 15 min | 1 |" in text
    assert "| A | 280 tension | 280 | 56 | n/a | 88 s (partial) | n/a | n/a (a kind not measured) |" in text
    assert "| C | 30 | 30 | ok 30 | 2 | 25 min | 40 min | 20 min | 15 min |" in text
    assert "| fast | 1 | 1 | 1791 | ok | 31.40 | 6.02 | 0.214 |" in text
    assert "template hashes match" in text


def test_markdown_says_when_the_engine_changed_after_measuring():
    text = report.markdown(_data(stale=True))
    assert "templates changed after some of these measurements" in text
    assert "ucs.py.j2: 1 run(s)" in text


def test_a_run_measured_under_the_raw_text_hash_of_the_same_templates_is_not_stale():
    data = _data(stale=True)
    data["current_templates_raw"] = {"ucs.py.j2": "old"}  # made before template hashes left comments out
    assert "template hashes match" in report.markdown(data)


def test_accuracy_summary_compares_smoke_scatter_with_fast_and_notes_failures():
    data = _data()
    for i, fc in enumerate((30e6, 34e6)):
        data["runs"][f"s{i}"] = {"key": f"s{i}", "kind": "ucs", "status": "ok", "cached": False, "cpu_s": 5.0,
                                 "wall_script_s": 6.0, "macro": {"fc": fc, "E": 6.02e9, "nu": 0.214}}
        data["accuracy"].append({"profile": "smoke", "seed": i + 1, "rate_factor": 1.0, "run": f"s{i}"})
    data["runs"]["r2"].update(status="failed", reason="failed: the confinement did not settle")
    text = report.markdown(data)
    # mean 32 ± 2.83 MPa against 31.4 MPa: +2 %; 61.25 s / 5 s = 12x
    assert "fc 32.00 ± 2.83 MPa vs 31.40 MPa (+2 %)" in text
    assert "costs 12× a smoke run" in text
    assert "- fast tension: failed: the confinement did not settle (a failed run's" in text


def test_two_bench_processes_sharing_a_folder_keep_each_others_results(tmp_path):
    from benchmarks.run import Bench

    a = Bench(tmp_path, timeout=None, log=lambda *_: None)   # e.g. a long --paper call, started first
    b = Bench(tmp_path, timeout=None, log=lambda *_: None)   # a per-kind refresh, started later
    b.data["runs"]["new"] = {"key": "new", "kind": "ucs"}
    b.touched.add(("runs", "new"))
    b.set_kind("fast", "ucs", {"run": "new", "packing": None})
    b.set_accuracy([{"profile": "fast", "seed": 1, "rate_factor": 1.0, "run": "new"}])
    b.save()
    a.data.setdefault("kinds", {})["fast"] = {"ucs": {"run": "stale", "packing": None}}  # loaded earlier
    a.set_kind("paper", "ucs", {"run": "p", "packing": None})
    a.set_accuracy([{"profile": "paper", "seed": 1, "rate_factor": 1.0, "run": "p"}])
    a.save()
    data = Bench(tmp_path, timeout=None).data
    assert data["kinds"]["fast"]["ucs"]["run"] == "new"        # a's stale copy does not win
    assert data["kinds"]["paper"]["ucs"]["run"] == "p"
    assert {r["run"] for r in data["accuracy"]} == {"new", "p"}
    assert "new" in data["runs"]


def test_a_run_measured_under_its_legacy_key_keeps_its_measurement_and_is_not_run(tmp_path, monkeypatch):
    import h5py

    from benchmarks import run as bench_run
    from benchmarks.extrapolation import kind_spec
    from slt_cli.engine import runner

    spec = kind_spec("ucs", "smoke")
    planned = runner.plan_run(spec)
    old = tmp_path / "runs" / planned.legacy_key
    old.mkdir(parents=True)
    with h5py.File(old / "result.h5", "w") as f:
        f.attrs["status"] = "ok"
    bench = bench_run.Bench(tmp_path, timeout=None, log=lambda *_: None)
    bench.data["runs"][planned.legacy_key] = {"key": planned.legacy_key, "kind": "ucs", "status": "ok",
                                              "cpu_s": 61.25, "path": str(old / "result.h5")}
    monkeypatch.setattr(bench_run.subprocess, "run", lambda *a, **k: pytest.fail("a finished run ran again"))
    rec = bench.measure(spec)
    assert rec["key"] == planned.key and rec["cpu_s"] == 61.25
    assert planned.result_path(tmp_path).exists() and not old.exists()


def test_marked_sections_survive_a_rewrite_and_are_replaced_in_place(tmp_path):
    from benchmarks import sections
    doc = tmp_path / "b.md"
    doc.write_text("# title\n\n## 1. run.py's\n\nold\n")
    sections.splice(doc, "overhead", ["## 8. overhead", "", "ratio 1.2"])
    sections.splice(doc, "accuracy", ["## 7. accuracy", "", "v1"])
    sections.splice(doc, "overhead", ["## 8. overhead", "", "ratio 1.08"])
    text = doc.read_text()
    assert text.count("overhead:begin") == 1 and "ratio 1.08" in text and "ratio 1.2" not in text
    new = sections.kept_sections(doc, "# title\n\n## 1. run.py's\n\nnew\n")
    assert "new" in new and "old" not in new and "ratio 1.08" in new and "v1" in new
    assert new.index("accuracy:begin") > new.index("overhead:begin")  # kept in their order


def test_accuracy_reference_is_the_two_rate_extrapolation_and_errors_use_it():
    from benchmarks import accuracy
    runs = {"a": (40e6, 1.0), "b": (38e6, 0.5), "c": (43e6, 2.0), "d": (41e6, 1.0)}
    data = {"runs": {k: {"status": "ok", "macro": {"fc": v}, "cpu_s": 10.0 / r} for k, (v, r) in runs.items()},
            "accuracy_all": [{"test": "ucs", "profile": "fast", "seed": 2 if k == "d" else 1, "rate_factor": r,
                              "dt_safety": 0.7, "run": k} for k, (v, r) in runs.items()]}
    t = accuracy.table(data)["ucs"]
    assert t["refs"]["fast"][0] == pytest.approx(36e6)          # 2 * 38 - 40
    assert accuracy.bias(t, "fast") == pytest.approx(40 / 36 - 1)
    mean, sd, n = accuracy.seed_scatter(t["rows"], "fast")
    assert (mean, n) == (pytest.approx(40.5e6), 2) and sd == pytest.approx(0.7071e6, rel=1e-3)
    assert accuracy.cost_ratio(t["rows"], "fast", 2.0) == pytest.approx(0.5)
    assert "+11.1%" in "\n".join(accuracy.markdown(data))


def test_loop_scatter_lab_values_are_scatter_free_or_the_mean_over_specimens():
    from benchmarks.research import loop_scatter as ls
    import synthetic_rock as T

    model = ls.Scattered(rep=3)
    clean = ls.lab_values(model, T.TRUTH, 0)
    exact = T.Model.macro(model, T.TRUTH, 7)
    assert clean["fc"] == exact["fc"] and clean["sigma_t"] == exact["sigma_t"]
    one = ls.lab_values(model, T.TRUTH, 1)
    assert one["sigma_t"] != pytest.approx(exact["sigma_t"], rel=1e-6)  # one specimen carries its scatter
    three = ls.lab_values(model, T.TRUTH, 3)
    labs = [model.lab(T.TRUTH, seed=s) for s in (7, 8, 9)]
    assert three["fc"] == pytest.approx(sum(x["fc"] for x in labs) / 3)
    assert three["triaxial"][1]["peak"] == pytest.approx(sum(x["triaxial"][1]["peak"] for x in labs) / 3)


def test_specimen_scatter_scales_every_smoke_specimen_and_the_disk_floor(monkeypatch):
    from benchmarks.research import specimen_scatter as ss
    from slt_cli.engine import scenes
    from slt_cli.engine.kinds import KINDS

    for name in ("brazilian", "ucs", "biaxial", "tension", "shear"):
        monkeypatch.setitem(KINDS[name].widths, "smoke", KINDS[name].widths["smoke"])
    monkeypatch.setitem(scenes.MIN_DISKS, "smoke", scenes.MIN_DISKS["smoke"])
    before = {n: KINDS[n].widths["smoke"] for n in ("brazilian", "biaxial")}
    ss.scale_smoke(1.5)
    assert KINDS["brazilian"].widths["smoke"] == pytest.approx(1.5 * before["brazilian"])
    assert KINDS["biaxial"].widths["smoke"] == pytest.approx(1.5 * before["biaxial"])
    assert scenes.MIN_DISKS["smoke"] == 450 and KINDS["ucs"].widths["fast"] == 25e-3
    assert ss.seeds_of("3-5") == [3, 4, 5] and ss.seeds_of("7") == [7]


def test_roundtrip_errors_against_the_lab_are_named_as_the_report_names_targets():
    from benchmarks.roundtrip import errors_against

    lab = {"sigma_t": 10.0, "fc": 40.0, "E": 5.0, "nu": 0.2, "triaxial": [{"confining": 1e6, "peak": 50.0}]}
    sim = {"sigma_t": 11.0, "fc": 36.0, "E": 5.0, "nu": 0.25, "triaxial": [{"confining": 1e6, "peak": 55.0}]}
    got = errors_against(sim, lab)
    assert got == pytest.approx({"E": 0.0, "nu": 0.25, "fc": -0.1, "triaxial@1MPa": 0.1, "sigma_t": 0.1})
    assert list(got) == ["E", "nu", "fc", "triaxial@1MPa", "sigma_t"]


def test_the_strength_ratio_relation_is_what_the_committed_runs_give(tmp_path, capsys):
    """tables/yade/reach/strength_ratio.csv is regenerated from the committed plan results and docs/data."""
    from pathlib import Path

    from benchmarks.research import strength_ratio_jacobian as srj

    out = tmp_path / "strength_ratio.csv"
    assert srj.main(["--curve", str(out)]) == 0
    shipped = Path(srj.ROOT) / "tables" / "yade" / "reach" / "strength_ratio.csv"
    assert out.read_text() == shipped.read_text()
    printed = capsys.readouterr().out
    assert "| 0.5-0.75 |" in printed and "## 4. The relation" in printed


def test_accuracy_across_profiles_reads_smoke_and_fast_against_the_paper_mean(tmp_path):
    from benchmarks import accuracy_profiles as ap

    rows = [{"test": "ucs", "profile": p, "seed": s, "status": "ok", "value_MPa": v, "cpu_s": c, "n_disks": 1}
            for p, s, v, c in (("paper", 1, 35.0, 660.0), ("paper", 2, 33.0, 680.0), ("fast", 1, 37.0, 42.0),
                               ("fast", 2, 36.0, 44.0), ("fast", 3, 38.0, 40.0), ("smoke", 1, 40.0, 4.0))]
    rows.append({"test": "brazilian", "profile": "fast", "seed": 1, "status": "ok", "value_MPa": 6.9,
                 "cpu_s": 30.0, "n_disks": 1})
    path = tmp_path / "a.csv"
    ap.write_csv(rows, path)
    tab = ap.summary(ap.read_csv(path))
    assert tab["ucs"]["paper"]["mean"] == 34.0
    assert tab["ucs"]["fast"]["error"] == pytest.approx(37.0 / 34.0 - 1.0)
    assert tab["ucs"]["smoke"]["errors"] == [pytest.approx(40.0 / 34.0 - 1.0)]
    assert tab["brazilian"]["fast"]["error"] is None  # no paper run: nothing to read it against
    lines = "\n".join(ap.markdown(tab))
    assert "| fc | 34.00 ± 1.41 (2) | 670.0 | +8.8% ± 2.9% (3) | 42.0 | +17.6% (1) | 4.0 |" in lines
    assert "| σt (Brazilian) | not measured | n/a | n/a (1) | 30.0 |" in lines
    assert ap.jobs(("ucs",))[-2:] == [("ucs", "paper", 1), ("ucs", "paper", 2)]
    assert "wrote" in ap.figure(tab, tmp_path / "f.png") and (tmp_path / "f.png").stat().st_size > 10_000
