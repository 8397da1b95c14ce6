"""Export of a calibration: micro.json, final_set_yade.py (self-contained, packing embedded), PFC2D listing."""

from __future__ import annotations

import ast
import json
import re
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from slt_cli import export
from slt_cli.errors import InputError
from slt_cli.cli import cli
from slt_cli.engine import runner, scenes


MICRO = {"rmin": 2e-4, "ratio": 2.0, "sigma_cn": 11.454e6, "tau_cs": 22.908e6, "kk": 2.1718, "E_c": 13.135e9,
         "mu": 1.7}


def _packing(path, n=40, seed=3):
    rng = np.random.default_rng(seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, "w") as f:
        for k, v in (("x", rng.random(n) * 0.01), ("y", rng.random(n) * 0.01), ("r", 2e-4 + rng.random(n) * 2e-4)):
            f.create_dataset("disks/" + k, data=v)
        f.attrs.update(status="ok", width=0.01, height=0.01, porosity=0.16, coordination=4.0, n_disks=n, seed=1,
                       E_gen=1e9, stress=1e5, run_key="pk")


def rendered_run(tmp_path, simulated=None, seeds=(1,), micro=MICRO):
    """A report doc whose final set's UCS runs (one per seed) hold the real rendered scripts (not run)."""
    out = tmp_path / "out"
    runs, packings = [], {}
    for seed in seeds:
        spec = scenes.test_spec("ucs", micro, profile="smoke", seed=seed)
        planned = runner.plan_run(spec)
        folder = planned.folder(out)
        folder.mkdir(parents=True)
        (folder / "script.py").write_text(runner._render(planned, out, None))
        _packing(planned.packing.result_path(out), seed=seed)
        packings[seed] = planned.packing.result_path(out)
        with h5py.File(folder / "result.h5", "w") as f:
            f.attrs.update(status="ok", kind="ucs", spec=json.dumps(planned.spec), yade_version="2023.02a",
                           template_hash=planned.template_hash)
            f.create_group("specimen").attrs.update(n_disks=40, n_bonds=70, width=0.01, height=0.01)
        runs.append({"set": "adjusted1", "test": f"ucs seed {seed}", "kind": "ucs", "seed": seed, "status": "ok",
                     "path": str(folder / "result.h5")})
    simulated = simulated or {"sigma_t": 5.95e6, "fc": 23.7e6, "E": 8.7e9, "nu": 0.24}
    by_seed = {str(s): {k: v * (1 + 0.02 * i) for k, v in simulated.items()} for i, s in enumerate(seeds)}
    mean = {k: float(np.mean([b[k] for b in by_seed.values()])) for k in simulated}
    doc = {"name": "sandstone", "converged": False, "tables": "paper",
           "settings": {"profile": "smoke", "seed": seeds[0], "out": str(out)},
           "final": {"set": "adjusted1", "micro": dict(micro), "simulated": mean, "seeds": list(seeds), "by_seed": by_seed},
           "runs": [{"set": "adjusted1", "test": "brazilian seed 1", "kind": "brazilian", "seed": 1, "status": "ok",
                     "path": "elsewhere/result.h5"}] + runs}
    return doc, packings[seeds[0]] if len(seeds) == 1 else packings


def test_micro_json_is_si_with_units_and_the_engine_version(tmp_path):
    doc, _ = rendered_run(tmp_path)
    m = export.micro_doc(doc)
    p = m["parameters"]
    assert p["E_c"] == {"value": 13.135e9, "unit": "Pa", "meaning": p["E_c"]["meaning"]}
    assert p["rmax"]["value"] == pytest.approx(4e-4) and p["rmin"]["unit"] == "m" and p["kk"]["unit"] == "1"
    assert p["porosity"]["value"] == 0.16 and p["density"]["unit"] == "kg/m^3"
    assert m["engine"] == {"name": "YADE", "version": "2023.02a", "template_hash": m["engine"]["template_hash"]}
    assert m["simulated"]["fc"] == {"value": 23.7e6, "unit": "Pa"} and m["ucs_specimen"]["n_disks"] == 40
    assert m["seeds"] == [1] and m["simulated_by_seed"]["1"]["fc"] == 23.7e6


GAMMA = {**MICRO, "bond_range": 0.33}  # the sandstone example's final set carries a bond range


def _run_micro(m: dict) -> dict:
    """micro.json's parameters a run's spec takes (not the derived ones)."""
    return {k: p["value"] for k, p in m["parameters"].items() if not p.get("derived")}


def test_every_micro_parameter_a_spec_holds_is_exported():
    """One list (scenes.MICRO_NAMES): a micro-parameter added to the spec is exported, with its unit."""
    assert set(scenes.MICRO_NAMES) | set(export.DERIVED) == set(export.PARAMETERS)
    assert "bond_range" in scenes.MICRO_NAMES


def test_micro_json_rebuilds_the_final_sets_runs_with_their_keys(tmp_path):
    """Issue 23.1: micro.json had no bond_range, so the set rebuilt from it (gamma 0) was another model
    (the mudstone: fc -42%, E -27%).  Rebuilt from micro.json, the spec is the one the final set's runs
    were keyed with, on every seed, through scenes and through `slt run`'s options."""
    from slt_cli.commands.run import MICRO_OPTIONS, build_spec
    doc, _ = rendered_run(tmp_path, seeds=(1, 2), micro=GAMMA)
    m = json.loads(json.dumps(export.micro_doc(doc)))  # as written
    assert m["parameters"]["bond_range"]["value"] == 0.33 and m["parameters"]["rmax"]["derived"]
    micro = _run_micro(m)
    assert sorted(micro) == sorted(scenes.MICRO_NAMES)
    cli_names = {opt.key: name for name, opt in MICRO_OPTIONS.items()}
    assert set(cli_names) == set(micro)  # slt run takes every micro-parameter (--bond-range too)
    for rec in (r for r in doc["runs"] if r["kind"] == "ucs"):
        key = rec["path"].split("/")[-2]
        assert runner.plan_run(scenes.test_spec("ucs", micro, profile=m["profile"], seed=rec["seed"])).key == key
        unit = {"Pa": "Pa", "m": "m"}
        values = {cli_names[k]: f"{v!r} {unit[m['parameters'][k]['unit']]}" if m["parameters"][k]["unit"] in unit
                  else repr(v) for k, v in micro.items()}
        assert runner.plan_run(build_spec("ucs", m["profile"], rec["seed"], values)).key == key
    text = export.yade_script(doc)  # the YADE script is the runs' own: its bond gap and specs carry gamma
    assert "\nBOND_GAP = 0.33 " in text and all(c["SPEC"]["micro"]["bond_range"] == 0.33 for c in _cases(text).values())


def test_pfc2d_listing_carries_every_parameter_and_the_bond_range_as_a_gap(tmp_path):
    doc, _ = rendered_run(tmp_path, micro=GAMMA)
    text = export.pfc2d_listing(doc)
    for name in export.PARAMETERS:
        assert f";   {name} = " in text, name
    gap = 0.33 * (2e-4 + 4e-4)
    assert f"contact method bond gap {gap:.10g} range" in text and f"proximity {gap:.10g}" in text
    assert "no PFC equivalent for pairs of other sizes" in text  # what does not map is said
    doc, _ = rendered_run(tmp_path / "g0")
    text = export.pfc2d_listing(doc)
    assert "contact method bond gap 0 range" in text and "proximity" not in text


def test_moment_carrying_bonds_go_into_every_export(tmp_path):
    """micro.json carries the lever (it rebuilds the runs' keys), final_set_yade.py is the runs' script
    with the CBM's moment blocks, the PFC2D listing says why it has no command for them."""
    lever = {**MICRO, "rolling_stiffness": 2.0, "rolling_friction": 1.0}
    doc, _ = rendered_run(tmp_path, seeds=(1, 2), micro=lever)
    m = export.micro_doc(doc)
    assert m["parameters"]["rolling_stiffness"]["value"] == 2.0 and m["parameters"]["rolling_friction"]["value"] == 1.0
    for rec in (r for r in doc["runs"] if r["kind"] == "ucs"):
        spec = scenes.test_spec("ucs", _run_micro(m), profile="smoke", seed=rec["seed"])
        assert runner.plan_run(spec).key == rec["path"].split("/")[-2]
    text = export.yade_script(doc)
    assert "\nALPHA_KR = 2.0\nETA_ROLL = 1.0\n" in text and "always_use_moment_law = True" in text
    listing = export.pfc2d_listing(doc)
    assert ";   rolling_stiffness = 2 1" in listing and "rolling_stiffness: no PFC2D command below (linearcbond" in listing
    assert "rolling_friction: no PFC2D command below (rrlinear's rr_fric" in listing
    plain, _ = rendered_run(tmp_path / "plain")
    assert "ALPHA_KR" not in export.yade_script(plain)
    assert export.micro_doc(plain)["parameters"]["rolling_stiffness"]["value"] == 0.0


def test_micro_json_gives_the_reports_mean_and_each_seed(tmp_path):
    doc, _ = rendered_run(tmp_path, seeds=(1, 2))
    m = export.micro_doc(doc)
    assert m["seeds"] == [1, 2] and m["simulated"]["fc"]["value"] == doc["final"]["simulated"]["fc"]
    assert m["simulated_by_seed"]["2"]["fc"] == pytest.approx(23.7e6 * 1.02)


def _cases(text):
    """final_set_yade.py's CASES, evaluated (json.loads in it is the only call)."""
    block = text[text.index("CASES = {"):text.index("\nREPORT = ")]
    return eval(block.split(" = ", 1)[1], {"json": json})  # noqa: S307 - our own literal


def test_yade_script_embeds_every_seeds_packing_exactly_and_the_reports_numbers(tmp_path):
    doc, packings = rendered_run(tmp_path, seeds=(1, 2))
    text = export.yade_script(doc)
    compile(text, "final_set_yade.py", "exec")
    assert not re.search(r"^\s*(import|from)\s+slt", text, re.M)  # no slt import: runs without slt
    assert str(tmp_path) not in text  # no path of this machine: the packings are in the file
    cases = _cases(text)
    assert sorted(cases) == [1, 2]
    for seed, packing in packings.items():
        c = cases[seed]
        assert c["SEED"] == seed and c["SPEC"]["seed"] == seed and c["SPEC"]["packing_key"] == c["PACKING_KEY"]
        with h5py.File(packing) as f:
            for k in ("x", "y", "r"):
                assert np.array_equal(np.asarray(c["DISKS"][k]), f["disks/" + k][...])  # bit for bit
            assert c["DISKS"]["attrs"]["E_gen"] == 1e9 and c["DISKS"]["attrs"]["n_disks"] == 40
    assert cases[1]["DISKS"]["x"] != cases[2]["DISKS"]["x"]
    report = ast.literal_eval(text[text.index("\nREPORT = ") + 10:].split("\n", 1)[0])
    f = doc["final"]
    assert report == {"seeds": {s: {q: f["by_seed"][str(s)][q] for q in ("fc", "E")} for s in (1, 2)},
                      "mean": {q: f["simulated"][q] for q in ("fc", "E")}}
    for line in ('SPEC = CASE["SPEC"]', 'OUTPUT = _output(CASE["SEED"])', 'SEED = CASE["SEED"]',
                 'PACKING = _embedded_packing_file(CASE["DISKS"])', 'RUN_KEY = CASE["RUN_KEY"]'):
        assert text.count("\n" + line + "\n") == 1, line
    # the driver comes before the scene is built: without --seed the script runs itself once per seed
    assert text.index('if sys.argv[1:2] != ["--seed"]:') < text.index("\nSPEC = ") < text.index("\nfinish(run")
    assert "def elastic_window(" in text and "(mean fc 23.937 MPa, E 8.787 GPa)" in text


def test_yade_script_measures_e_and_nu_as_the_parser_does(tmp_path):
    """The copy of engine/series.py's window inside final_set_yade.py, run on its own (numpy and math
    only, as under Debian's interpreter), gives the parser's E and nu on a curve whose bonds start to
    break inside 20-50% of the peak (the window ends before the first break there)."""
    import math
    from slt_cli.engine.series import broken_bonds, elastic_window
    from test_parse import damaged_curve
    doc, _ = rendered_run(tmp_path)
    text = export.yade_script(doc)
    start = text.index("\nE_WINDOW = ")
    body = text[start:text.index("\nHERE = ", start)] + text[text.index("\ndef _crossing("):text.index("\ndef _measure(")]
    space = {"np": np, "math": math}
    exec(body, space)
    eps, s, bulk, lat, broken = damaged_curve(s_break=0.301)
    series = {"broken_normal": broken, "broken_shear": np.zeros_like(broken)}
    ours = elastic_window(s, eps, lat, bulk, broken=broken_bonds(series))
    theirs = space["elastic_window"](s, eps, lat, bulk, broken=space["broken_bonds"](series))
    assert theirs == ours and ours["E_window_top"] == pytest.approx(0.3) and ours["nu"] == pytest.approx(0.2)


def test_yade_script_refuses_seeds_whose_scripts_differ_beyond_the_seed(tmp_path):
    doc, _ = rendered_run(tmp_path, seeds=(1, 2))
    second = export.final_ucs_runs(doc)[2].parent / "script.py"
    second.write_text(second.read_text().replace("DAMPING = 0.7", "DAMPING = 0.5"))
    with pytest.raises(InputError, match="seeds 1 and 2 differ"):
        export.yade_script(doc)
    doc["runs"] = [r for r in doc["runs"] if r.get("seed") != 2 or r["kind"] != "ucs"]
    with pytest.raises(InputError, match="UCS run on seed 2"):
        export.yade_script(doc)


def test_pfc2d_listing_maps_the_cbm_to_linearcbond(tmp_path):
    doc, _ = rendered_run(tmp_path)
    text = export.pfc2d_listing(doc)
    assert "NOT TESTED IN PFC" in text
    assert "model linearcbond method deformability emod 1.3135e+10 kratio 2.1718" in text
    assert "cb_strength tensile 11454000 shear 22908000" in text and "property fric 1.7" in text


def test_cli_export_each_target_and_errors(tmp_path):
    doc, _ = rendered_run(tmp_path)
    report = tmp_path / "rep" / "report.json"
    report.parent.mkdir()
    report.write_text(json.dumps(doc))
    res = CliRunner().invoke(cli, ["export", str(report), "--to", "json", "--to", "pfc2d", "--out", str(tmp_path / "x")])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (tmp_path / "x").iterdir()) == ["final_set_pfc2d.txt", "micro.json"]
    res = CliRunner().invoke(cli, ["export", str(report), "--to", "yade"])
    assert res.exit_code == 0 and (report.parent / "final_set_yade.py").is_file()
    for bad, words in ((tmp_path / "none.json", "no such report"), (tmp_path / "x" / "micro.json", "not a report")):
        res = CliRunner().invoke(cli, ["export", str(bad)])
        assert res.exit_code == 2 and words in res.output and res.output.count("\n") == 1, res.output


def test_the_report_hook_writes_what_it_can_and_says_why_not(tmp_path):
    doc, _ = rendered_run(tmp_path)
    doc["runs"] = doc["runs"][:1]  # the UCS run is not where the report says
    got = export.report_files(doc, tmp_path / "rep")
    assert got["files"] == {"json": "micro.json", "pfc2d": "final_set_pfc2d.txt"}
    assert "rerun slt calibrate" in got["skipped"]["yade"]
    assert export.report_files({"final": None}, tmp_path / "none")["files"] == {}


@pytest.mark.yade
@pytest.mark.timeout(300)
def test_final_set_yade_py_run_by_hand_reproduces_each_seed_and_the_mean(tmp_path):
    """The acceptance check: the exported script under Debian's interpreter, without slt, gives the
    report's fc and E: each seed's run and the mean over the seeds the report gives (within 2%; in fact
    identical, one OpenMP thread being deterministic)."""
    from yade_helpers import run_test, yade_or_skip
    profile = yade_or_skip()
    runs, by_seed = [], {}
    for seed in (1, 2):
        result, props = run_test(tmp_path / "out", "ucs", micro=MICRO, seed=seed)
        assert props["status"] == "ok"
        by_seed[str(seed)] = {"fc": props["fc"], "E": props["E"]}
        runs.append({"set": "s", "test": f"ucs seed {seed}", "kind": "ucs", "seed": seed, "status": "ok",
                     "path": str(result.path)})
    mean = {q: (by_seed["1"][q] + by_seed["2"][q]) / 2 for q in ("fc", "E")}
    assert abs(by_seed["1"]["fc"] / by_seed["2"]["fc"] - 1) > 1e-6  # two packings: the mean is not one seed
    doc = {"name": "t", "settings": {"profile": "smoke", "seed": 1},
           "final": {"set": "s", "micro": MICRO, "simulated": mean, "seeds": [1, 2], "by_seed": by_seed},
           "runs": runs}
    made = export.write(doc, tmp_path / "rep", ("yade",))
    env = profile.env()  # Debian's interpreter, YADE's py folder, one thread, nothing of the venv
    proc = subprocess.run(profile.command(made["yade"].name), cwd=made["yade"].parent, env=env,
                          capture_output=True, text=True, timeout=280)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    got = {}
    for line in proc.stdout.splitlines():
        m = re.match(r"final set UCS (seed \d|mean of seeds 1, 2): fc ([\d.]+) MPa .* E ([\d.]+) GPa", line)
        if m:
            got[m.group(1)] = (float(m.group(2)), float(m.group(3)))
    assert set(got) == {"seed 1", "seed 2", "mean of seeds 1, 2"}, proc.stdout
    for what, ref in (("seed 1", by_seed["1"]), ("seed 2", by_seed["2"]), ("mean of seeds 1, 2", mean)):
        fc, e = got[what]
        assert fc == pytest.approx(ref["fc"] / 1e6, rel=0.02) and e == pytest.approx(ref["E"] / 1e9, rel=0.02), what
    assert (tmp_path / "rep" / "final_set_ucs_seed1.h5").is_file() and (tmp_path / "rep" / "final_set_ucs_seed2.h5").is_file()


def test_calibrate_writes_the_export_files_into_its_report_folder(fake_yade, tmp_path):
    from fake_yade import scene
    from fake_yade.fixtures import TEMPLATE_ROOT
    from slt_cli.paths import EXAMPLES
    res = CliRunner().invoke(cli, ["calibrate", str(EXAMPLES / "sandstone.yaml"), "--profile", "smoke",
                                   "--max-iter", "1", "--bond-range", "0", "--out", str(tmp_path / "out"),
                                   "--json", "--template-root", TEMPLATE_ROOT], obj={"kinds": scene.KINDS})
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    folder = tmp_path / "out" / "calibrate" / "sandstone" / "smoke"  # keyed by profile
    assert (folder / "micro.json").is_file() and (folder / "final_set_pfc2d.txt").is_file()
    micro = json.loads((folder / "micro.json").read_text())
    assert micro["parameters"]["sigma_cn"]["value"] == doc["final"]["micro"]["sigma_cn"]
    # the fake YADE's scripts are not YADE scripts: the YADE export says why it is missing
    assert "yade" in doc["export"]["skipped"] and doc["export"]["files"]["json"] == "micro.json"


def _report_as_calibrate_writes_it(tmp_path, micro=MICRO):
    """rendered_run's doc as `slt calibrate --out out` run in tmp_path/work leaves it: paths relative to
    that folder, the report in out/calibrate/sandstone/smoke."""
    work = tmp_path / "work"
    doc, _ = rendered_run(work, seeds=(1, 2), micro=micro)
    for rec in doc["runs"]:
        rec["path"] = str(Path(rec["path"]).relative_to(work)) if rec["path"].startswith(str(work)) else rec["path"]
    doc["settings"]["out"] = "out"
    folder = work / "out" / "calibrate" / "sandstone" / "smoke"
    folder.mkdir(parents=True)
    doc["report"] = {"dir": "out/calibrate/sandstone/smoke"}
    (folder / "report.json").write_text(json.dumps(doc))
    return folder / "report.json", doc


def test_export_finds_the_runs_from_any_working_directory(tmp_path, monkeypatch):
    """Issue 23.2: from another folder export said the runs were "not where the report says" (their paths
    are relative to where slt calibrate ran) after writing micro.json.  Resolved against the report now."""
    report, doc = _report_as_calibrate_writes_it(tmp_path, GAMMA)
    for cwd in (tmp_path / "elsewhere", report.parent, tmp_path / "work"):
        cwd.mkdir(exist_ok=True)
        monkeypatch.chdir(cwd)
        out = tmp_path / "x" / cwd.name
        res = CliRunner().invoke(cli, ["export", str(report), "--out", str(out)])
        assert res.exit_code == 0, res.output
        assert sorted(p.name for p in out.iterdir()) == sorted(export.FILES.values())
        m = json.loads((out / "micro.json").read_text())
        assert m["engine"]["version"] == "2023.02a" and m["parameters"]["bond_range"]["value"] == 0.33
        assert "seeds 1, 2" in (out / "final_set_yade.py").read_text()


def test_export_writes_nothing_when_one_file_cannot_be_made(tmp_path):
    """Issue 23.2: micro.json was written before the YADE script failed.  Now: one error line, no file."""
    report, doc = _report_as_calibrate_writes_it(tmp_path)
    script = next(report.parent.parent.parent.parent.glob("runs/*/script.py"))
    script.unlink()
    out = tmp_path / "x"
    res = CliRunner().invoke(cli, ["export", str(report), "--out", str(out)])
    assert res.exit_code == 2 and "has no script.py" in res.output and res.output.count("\n") == 1, res.output
    assert not out.exists() or list(out.iterdir()) == []


def test_calibrated_with_a_bond_range_micro_json_rebuilds_the_final_runs(fake_yade, tmp_path, monkeypatch):
    """Issue 23.1 end to end (fake YADE): calibrate at gamma 0.33 in one folder; the final set rebuilt from
    its micro.json has the run keys of the report's final UCS runs."""
    from fake_yade import scene
    from fake_yade.fixtures import TEMPLATE_ROOT
    from slt_cli.paths import EXAMPLES
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(cli, ["calibrate", str(EXAMPLES / "sandstone.yaml"), "--profile", "smoke",
                                   "--max-iter", "0", "--bond-range", "0.33", "--out", "out", "--json",
                                   "--template-root", TEMPLATE_ROOT], obj={"kinds": scene.KINDS})
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    m = json.loads((tmp_path / "out" / "calibrate" / "sandstone" / "smoke" / "micro.json").read_text())
    assert m["parameters"]["bond_range"]["value"] == doc["final"]["micro"]["bond_range"] > 0
    final = [r for r in doc["runs"] if r["set"] == doc["final"]["set"] and r["kind"] == "ucs"]
    assert {r["seed"] for r in final} == set(m["seeds"]) and len(final) == 2
    for r in final:
        spec = scenes.test_spec("ucs", _run_micro(m), profile=m["profile"], seed=r["seed"])
        assert runner.plan_run(spec, TEMPLATE_ROOT, scene.KINDS).key == r["key"]
