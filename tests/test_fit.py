"""`slt fit` on synthetic results with known coefficients (tests/fake_yade/synthetic.py) gives them back."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from click.testing import CliRunner

from slt_cli import lookup, paths
from slt_cli.cli import cli
from fake_yade import synthetic
from slt_cli.plans import fit, results

NOISE = 0.005  # relative, per macro value


def _cells(plan, noise=NOISE, **kw):
    res = fit.fit_plan(plan, synthetic.results_frame(plan, noise=noise, **kw))
    assert res.cells, res.notes
    return res


def _check_geometry_cells(res, tolerances):
    seen = set()
    for c in res.cells:
        if c.coefficient not in tolerances:
            continue
        truth = synthetic.coefficients(c.rmin_mm, c.ratio)[c.coefficient]
        assert c.value == pytest.approx(truth, rel=tolerances[c.coefficient]), (c, truth)
        assert 0.0 <= c.n_runs and c.r2 <= 1.0
        seen.add(c.coefficient)
    assert seen == set(tolerances)


def test_K_D_K_B_K_E_lines_through_origin():
    a, br, f = _cells("A"), _cells("BR"), _cells("F")
    _check_geometry_cells(a, {"K_D": 0.03})
    _check_geometry_cells(br, {"K_B": 0.03})
    _check_geometry_cells(f, {"K_E": 0.03})
    assert len(a.cells) == 56 and len(br.cells) == 56 and len(f.cells) == 8
    assert all(c.n_runs == 5 and c.r2 > 0.99 for c in a.cells + f.cells)


def test_plan_B_eq9_and_eq10():
    _check_geometry_cells(_cells("B"), {"a_D": 0.02, "b_D": 0.1})
    _check_geometry_cells(_cells("B", tension_form="eq10"), {"c_D": 0.02, "d_D": 0.2})


@pytest.mark.parametrize("plan,table", [("C", "table07"), ("G", "table12")])
def test_strength_ratio_bins_tables_7_and_12(plan, table):
    exact = _cells(plan, noise=0.0)
    assert len(exact.cells) == 11  # 5 bins with a and b, the ratio-1 bin with a + b
    for c in exact.cells:
        truth = synthetic.bin_truth(table, c.strength_ratio_lo, c.strength_ratio_hi)
        assert c.value == pytest.approx(truth[c.coefficient.rsplit("_", 1)[0]], abs=1e-6), c
    # within a bin sigma_cn and tau_cs are nearly proportional, so with noise a and b trade off
    # (as in the paper's tables); what the bin's fit predicts stays within a few per cent
    res = _cells(plan)
    for lo, hi in fit.BINS:
        got = {c.coefficient.rsplit("_", 1)[0]: c.value for c in res.cells if c.strength_ratio_lo == lo}
        truth = synthetic.bin_truth(table, lo, hi)
        for sr in ((lo, hi) if lo != hi else (lo,)):
            pred = got.get("a_plus_b") if lo == hi else got["a"] + got["b"] * sr
            want = truth["a_plus_b"] if lo == hi else truth["a"] + truth["b"] * sr
            assert pred == pytest.approx(want, rel=0.03), (lo, hi, got, truth)
    if plan == "G":  # cohesion from Mohr-Coulomb over three normal stresses per pair
        env = res.extra["mohr_coulomb"]
        assert len(env) == 30 and (env["n_normal_stresses"] == 3).all()
        assert sum(c.n_runs for c in res.cells if c.coefficient.startswith("a_")) <= 90


def test_plan_D_tables_8_10_11():
    res = _cells("D")
    _check_geometry_cells(res, {"c_U": 0.03, "d_U": 0.06, "a_U": 0.02, "b_U": 0.03, "h_U": 0.02})
    by = {}
    for c in res.cells:
        by.setdefault(c.coefficient, []).append(c)
    assert len(by["c_U"]) == 36 + 6 and len(by["a_U"]) == 7 and len(by["h_U"]) == 49
    assert len(by["e_U"]) == 36 and all(c.n_runs == 8 for c in by["c_U"])
    # e_U f_U g_U (curve_fit, 3 parameters) are poorly separable: check them on quieter data
    _check_geometry_cells(_cells("D", noise=0.001), {"e_U": 0.05, "f_U": 0.08, "g_U": 0.1})


def test_plan_H_eq26_friction():
    res = _cells("H", noise=0.001)
    _check_geometry_cells(res, {"b_s": 0.02, "c_s": 0.02, "d_s": 0.03})
    assert res.cells[0].n_runs == 21


def test_fits_that_lack_data_are_skipped_with_a_line():
    frame = synthetic.results_frame("A", noise=0.0)
    geo = (frame.rmin_mm == 0.1) & (frame.ratio == 1.2)
    frame.loc[geo & (frame.sigma_cn_MPa > 1), "status"] = "failed"
    res = fit.fit_plan("A", frame)
    assert len(res.cells) == 55
    assert any("Rmin 0.1 mm, ratio 1.2" in n and "needs 2" in n for n in res.notes)
    failed = synthetic.results_frame("D", noise=0.0, fail_every=2)  # half the runs failed
    res = fit.fit_plan("D", failed)
    assert res.cells and all(np.isfinite(c.value) for c in res.cells)
    empty = fit.fit_plan("H", synthetic.results_frame("H").assign(status="failed"))
    assert empty.cells == [] and empty.notes


def _write_results(out, plans):
    for plan in plans:
        path = results.results_path(plan, out)
        path.parent.mkdir(parents=True, exist_ok=True)
        synthetic.results_frame(plan, noise=NOISE).to_csv(path, index=False)


def test_cli_fit_writes_tables_in_the_paper_layout(tmp_path):
    out, to = tmp_path / "out", tmp_path / "yade"
    _write_results(out, ["C", "D", "H", "BR"])
    res = CliRunner().invoke(cli, ["fit", "C,D,H", "--out", str(out), "--to", str(to), "--no-figures"])
    assert res.exit_code == 0, res.output
    assert "wrote" in res.output and "table08.csv" in res.output
    names = sorted(p.name for p in to.glob("*.csv"))
    assert names == ["table07.csv", "table08.csv", "table10.csv", "table11.csv", "table13.csv"]
    paper_cols = next(csv.reader(open(paths.PAPER_TABLES / "table08.csv")))
    cols = next(csv.reader(open(to / "table08.csv")))
    assert cols[:len(paper_cols)] == paper_cols and "n_runs" in cols
    row = next(csv.DictReader(open(to / "table08.csv")))
    assert row["source"].startswith("plan D, slt fit, 20") and int(row["n_runs"]) == 8
    # the fitted set reads as a table set, as `slt calibrate --tables DIR` will
    tables = lookup.load(to)
    h = tables.lookup("h_U", rmin=0.2e-3, ratio=2, strength_ratio=1)
    assert h.value == pytest.approx(synthetic.coefficients(0.2, 2)["h_U"], rel=0.02)
    assert (out / "plans" / "H" / "mohr_coulomb.csv").is_file()
    assert not (out / "plans" / "H" / "figures").exists()


def test_cli_fit_table4_keeps_the_other_plans_rows(tmp_path):
    # table 4 holds two plans: fitting BR keeps A's rows and the reverse
    out, to = tmp_path / "out", tmp_path / "yade"
    _write_results(out, ["A", "BR"])
    for spec in ("A", "BR", "A"):
        assert CliRunner().invoke(cli, ["fit", spec, "--out", str(out), "--to", str(to),
                                        "--no-figures"]).exit_code == 0
    coefs = [r["coefficient"] for r in csv.DictReader(open(to / "table04.csv"))]
    assert coefs.count("K_D") == 56 and coefs.count("K_B") == 56


def test_cli_fit_json_and_missing_results(tmp_path):
    out = tmp_path / "out"
    _write_results(out, ["F"])
    res = CliRunner().invoke(cli, ["fit", "F,E", "--out", str(out), "--to", str(tmp_path / "t"),
                                   "--json", "--no-figures"])
    assert res.exit_code == 0, res.output
    import json
    doc = json.loads(res.output)
    assert doc["plans"]["F"]["cells"] == 8 and doc["plans"]["E"]["runs"] == 0
    assert any("plan E: no results" in n for n in doc["notes"])
    res = CliRunner().invoke(cli, ["fit", "A", "--out", str(tmp_path / "nothing")])
    assert res.exit_code == 2 and res.output.count("\n") <= 1 and "run-plan" in res.output
    res = CliRunner().invoke(cli, ["fit", "Q", "--out", str(out)])
    assert res.exit_code == 2 and "unknown plan 'Q'" in res.output


def test_cli_fit_figures(tmp_path):
    out = tmp_path / "out"
    _write_results(out, ["H", "C"])
    res = CliRunner().invoke(cli, ["fit", "C,H", "--out", str(out), "--to", str(tmp_path / "t")])
    assert res.exit_code == 0, res.output
    for plan, name in (("H", "fig15_tanphi_vs_mu.png"), ("C", "fig10_fc_vs_min_strength.png")):
        png = out / "plans" / plan / "figures" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000


def test_cli_fit_summarises_notes_one_line_per_plan(tmp_path):
    out = tmp_path / "out"
    frame = synthetic.results_frame("A", noise=NOISE)
    frame.loc[frame.sigma_cn_MPa > 1, "status"] = "failed"  # most geometries cannot be fitted
    path = results.results_path("A", out)
    path.parent.mkdir(parents=True)
    frame.to_csv(path, index=False)
    args = ["fit", "A", "--out", str(out), "--to", str(tmp_path / "t"), "--no-figures"]
    short = CliRunner().invoke(cli, args)
    full = CliRunner().invoke(cli, args + ["--verbose"])
    assert short.exit_code == 0 and full.exit_code == 0, short.output
    n_full = full.output.count("note: plan A")
    assert n_full > 10 and short.output.count("note: plan A") == 1
    assert f"and {n_full - 1} more notes for plan A; --verbose" in short.output


def test_every_fitted_row_records_its_provenance(tmp_path):
    out, to = tmp_path / "out", tmp_path / "yade"
    frame = synthetic.results_frame("C", noise=NOISE, profile="smoke", seed=3)
    path = results.results_path("C", out)
    path.parent.mkdir(parents=True)
    frame.to_csv(path.with_name("results.csv.gz"), index=False)  # the gzipped copy tables/yade keeps
    res = CliRunner().invoke(cli, ["fit", "C", "--out", str(out), "--to", str(to), "--no-figures"])
    assert res.exit_code == 0, res.output
    rows = list(csv.DictReader(open(to / "table07.csv")))
    assert len(rows) == 11
    for row in rows:
        assert row["profile"] == "smoke" and row["seeds"] == "3" and int(row["n_runs"]) > 0
        assert row["date"][:2] == "20" and row["commit"] and 0 <= float(row["r2"]) <= 1


def test_provenance_lists_profiles_and_seeds_of_ok_runs_only():
    import pandas as pd
    from slt_cli.plans import provenance

    frame = pd.DataFrame({"status": ["ok", "ok", "failed"], "profile": ["smoke"] * 3, "seed": [2, 1, 7]})
    assert provenance.of_results(frame) == {"profile": "smoke", "seeds": "1 2"}


def test_cli_fit_figures_folder_option(tmp_path):
    out = tmp_path / "out"
    _write_results(out, ["C"])
    res = CliRunner().invoke(cli, ["fit", "C", "--out", str(out), "--to", str(tmp_path / "t"),
                                   "--figures", str(tmp_path / "figs")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "figs" / "C" / "fig10_fc_vs_min_strength.png").is_file()
    assert not (out / "plans" / "C" / "figures").exists()
