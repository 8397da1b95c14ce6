"""Consolidation: a plan's runs (canned result.h5 files) -> out/plans/<PLAN>/results.csv."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pandas as pd
import pytest

from slt_cli.engine.spec import canonical_json
from fake_yade import synthetic
from slt_cli.plans import definitions, results


def write_result(path, spec, status="ok", reason="", macro=None):
    """A result.h5 in docs/architecture.md's layout whose curves peak at ``macro`` (SI)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    macro = macro or synthetic.macro(spec)
    n = 40
    t = np.linspace(0, 1, n)
    peak = next(v for k, v in macro.items() if k in ("sigma_t", "fc", "tau_peak"))
    stress = peak * np.minimum(t / 0.6, 1.0 - (t - 0.6).clip(0) * 1.5)
    E = macro.get("E", 1e10)
    with h5py.File(path, "w") as h5:
        for k, v in {"status": status, "reason": reason, "kind": spec["kind"],
                     "spec": canonical_json(spec), "run_key": path.parent.name, "seed": spec["seed"],
                     "yade_version": "canned", "template_hash": "x", "steps": 1234, "dt": 1e-8,
                     "wall_time": 2.5}.items():
            h5.attrs[k] = v
        s = h5.create_group("series")
        s["time"], s["steps"] = t, np.arange(n, dtype=float)
        s["axial_stress"], s["axial_strain"] = stress, stress / E
        s["lateral_strain"] = -macro.get("nu", 0.2) * stress / E
        for name in ("lateral_stress", "unbalanced", "kinetic"):
            s[name] = np.zeros(n)
        s["broken_normal"], s["broken_shear"] = np.linspace(0, 30, n), np.linspace(0, 12, n)
        if spec["kind"] == "shear":
            s["shear_stress"], s["shear_displacement"] = stress, t * 1e-4
            s["normal_stress"] = np.full(n, spec["loading"]["normal_stress"])
        sp = h5.create_group("specimen")
        for k, v in {"n_disks": 900, "n_bonds": 1800, "coordination": 4.1, "porosity": 0.16,
                     "width": 0.025, "height": 0.025, "packing_key": "p"}.items():
            sp.attrs[k] = v


@pytest.fixture
def stub_parser(monkeypatch):
    """parse.macro_properties stand-in: the macro values stored as the spec's synthetic truth."""
    def macro_properties(path):
        with h5py.File(path, "r") as h5:
            spec = json.loads(h5.attrs["spec"])
            status = h5.attrs["status"]
            out = {"status": status, "reason": h5.attrs["reason"], "steps": int(h5.attrs["steps"]),
                   "wall_time": float(h5.attrs["wall_time"]),
                   "coordination": float(h5["specimen"].attrs["coordination"]),
                   "n_disks": int(h5["specimen"].attrs["n_disks"])}
        if status == "ok":
            out.update(synthetic.macro(spec))
        return out
    monkeypatch.setattr(results, "macro_properties", macro_properties)


def test_consolidate_finds_runs_by_scanning_and_writes_csv(tmp_path, stub_parser):
    runs = definitions.expand("C", profile="smoke")
    # three runs in folders named anything (as if the template hash changed), one failed
    for i, run in enumerate(runs[:3]):
        full = dict(run.spec, packing_key="abc")  # the runner adds the packing's key
        write_result(tmp_path / "runs" / f"k{i}" / "result.h5", full,
                     status="failed" if i == 2 else "ok", reason="diverged: NaN" if i == 2 else "")
    (tmp_path / "runs" / "junk").mkdir()
    (tmp_path / "runs" / "junk" / "result.h5").write_text("not hdf5")
    frame = results.consolidate("C", tmp_path)
    path = tmp_path / "plans" / "C" / "results.csv"
    assert path.is_file()
    back = pd.read_csv(path)
    assert len(back) == len(frame) == 30 and list(back.columns) == results.COLUMNS
    assert list(back["status"][:3]) == ["ok", "ok", "failed"]
    assert (back["status"][3:] == results.MISSING).all()
    assert back.loc[2, "reason"] == "diverged: NaN" and np.isnan(back.loc[2, "fc_MPa"])
    assert back.loc[0, "fc_MPa"] == pytest.approx(synthetic.ucs(runs[0].spec["micro"]) * 1e-6)
    assert back.loc[0, "run_key"] == "k0" and back.loc[0, "result"] == "runs/k0/result.h5"
    assert back.loc[0, "wall_time_s"] == 2.5 and back.loc[0, "steps"] == 1234
    assert back.loc[0, "coordination"] == 4.1 and back.loc[0, "profile"] == "smoke"
    assert back.loc[0, "broken_normal"] == 30 and back.loc[0, "broken_shear"] == 12
    assert back.loc[1, "sigma_cn_MPa"] == 5 and back.loc[1, "tau_cs_MPa"] == 10
    assert results.summary(back) == {"runs": 30, "missing": 27, "ok": 2, "failed": 1}


def test_consolidate_uses_the_runners_key_and_infers_the_profile(tmp_path, stub_parser):
    from slt_cli.engine import runner

    runs = definitions.expand("F", profile="smoke")
    planned = runner.plan_run(runs[5].spec)  # the runner's own folder for this run
    write_result(planned.result_path(tmp_path), planned.spec)
    frame = results.consolidate("F", tmp_path)  # no profile given: the one whose runs are there
    assert frame.loc[5, "status"] == "ok" and frame.loc[5, "run_key"] == planned.key
    assert frame.loc[5, "E_GPa"] == pytest.approx(synthetic.young(runs[5].spec["micro"]) * 1e-9)
    assert (frame["profile"] == "smoke").all() and (frame["status"] == "ok").sum() == 1
    # a file whose spec attribute does not match (stored in another form) is found by the key
    other = runner.plan_run(runs[7].spec)
    write_result(other.result_path(tmp_path), planned.spec)
    with h5py.File(other.result_path(tmp_path), "a") as h5:
        h5.attrs["spec"] = "{}"
    frame = results.consolidate("F", tmp_path, profile="smoke")
    assert frame.loc[7, "status"] != results.MISSING and frame.loc[7, "run_key"] == other.key


def test_consolidated_table_feeds_the_fit(tmp_path, stub_parser):
    from slt_cli.plans import fit

    for i, run in enumerate(definitions.expand("A", profile="smoke")):
        if run.params["rmin_mm"] == 0.2 and run.params["ratio"] in (1.67, 2):
            write_result(tmp_path / "runs" / f"a{i}" / "result.h5", run.spec)
    res = fit.fit_plan("A", results.consolidate("A", tmp_path, profile="smoke"))
    assert sorted(c.ratio for c in res.cells) == [1.67, 2]
    for c in res.cells:
        assert c.value == pytest.approx(synthetic.coefficients(0.2, c.ratio)["K_D"]) and c.n_runs == 5
    assert len(res.notes) == 54  # every other geometry has no ok run: one line each


def test_results_with_the_real_parser(tmp_path):
    parse = pytest.importorskip("slt_cli.engine.parse", reason="engine.parse not written yet")
    run = definitions.expand("C", profile="smoke")[0]
    write_result(tmp_path / "runs" / "r0" / "result.h5", run.spec)
    frame = results.consolidate("C", tmp_path, profile="smoke")
    assert frame.loc[0, "status"] == "ok", frame.loc[0, "reason"]
    want = parse.macro_properties(tmp_path / "runs" / "r0" / "result.h5")["fc"] * 1e-6
    assert frame.loc[0, "fc_MPa"] == pytest.approx(want)
