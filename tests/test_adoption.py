"""Campaigns kept across the change of key scheme (engine/adoption.py), with the fake YADE: runs finished
when template hashes covered the raw text are adopted under their new keys, never rerun, and dry runs
count them done without moving them."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from slt_cli.cli import cli
from slt_cli.commands import run_plan as rp
from slt_cli.engine import identity, integrity, runner, templates

from fake_yade import scene
from fake_yade.fixtures import TEMPLATE_ROOT
from test_calibrate_verify import TRUTH2, synthetic_yaml


@pytest.fixture
def legacy_scheme():
    """While on: keys as slt made them before (raw-text template hashes); ``off()`` restores today's."""
    patch = pytest.MonkeyPatch()

    class Scheme:
        def on(self):
            patch.setattr(templates, "template_hashes",
                          lambda name, root=None: (templates.raw_template_hash(name, root),) * 2)

        def off(self):
            patch.undo()
    yield Scheme()
    patch.undo()


def plan(spec):
    return identity.plan_run(spec, TEMPLATE_ROOT, scene.KINDS)


def run(spec, out):
    return runner.run_one(spec, out, template_root=TEMPLATE_ROOT, kinds=scene.KINDS)


def launches(fake_yade) -> dict:
    return {k: len(fake_yade.calls(k)) for k in ("packing", "tension")}


def test_a_run_and_its_packing_made_under_legacy_keys_are_adopted_not_rerun(fake_yade, legacy_scheme, tmp_path):
    out = tmp_path / "out"
    a, b, c = (scene.make_spec("tension", sigma_cn=s) for s in (1e6, 2e6, 3e6))  # one packing for the three
    legacy_scheme.on()
    old = [run(s, out) for s in (a, b)]
    legacy_scheme.off()
    assert launches(fake_yade) == {"packing": 1, "tension": 2}
    pa = plan(a)
    assert pa.legacy_key == old[0].key != pa.key  # the key changed; the legacy key finds the old folder
    assert pa.packing.legacy_key == json.loads((old[0].path.parent / identity.SPEC).read_text())["packing_key"]

    # a dry run's question: done, and nothing moved
    assert runner.is_done(pa, out) and not pa.folder(out).exists() and old[0].path.exists()

    res = run(a, out)
    assert res.cached and res.ok and res.key == pa.key and launches(fake_yade) == {"packing": 1, "tension": 2}
    folder = pa.folder(out)
    assert not old[0].path.parent.exists() and integrity.problem(folder / identity.RESULT) is None
    assert json.loads((folder / identity.SPEC).read_text()) == pa.spec  # the statepoint of its new key
    assert f"adopted {old[0].key} as {pa.key}" in (folder / identity.LOG).read_text()

    # a run never made before: its legacy packing is adopted, only the test runs
    res = run(c, out)
    assert res.ok and not res.cached and launches(fake_yade) == {"packing": 1, "tension": 3}
    assert plan(c).packing.folder(out).exists() and not plan(c).packing.folder(out, pa.packing.legacy_key).exists()
    # and the other legacy run (same packing) is adopted as it is asked for
    assert run(b, out).cached and launches(fake_yade) == {"packing": 1, "tension": 3}


def test_a_damaged_legacy_result_is_not_adopted_and_the_run_runs_again(fake_yade, legacy_scheme, tmp_path):
    out = tmp_path / "out"
    spec = scene.make_spec("tension")
    legacy_scheme.on()
    old = run(spec, out)
    legacy_scheme.off()
    data = bytearray(old.path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    old.path.write_bytes(bytes(data))
    assert not runner.is_done(plan(spec), out)
    res = run(spec, out)
    assert res.ok and not res.cached and len(fake_yade.calls("tension")) == 2
    assert old.path.exists()  # left where it was, for whoever looks into it


def invoke_plan(*args):
    return CliRunner().invoke(cli, ["run-plan", "T", "--template-root", TEMPLATE_ROOT, *args],
                              obj={"kinds": scene.KINDS})


def test_run_plan_counts_a_legacy_campaign_done_and_adopts_it_without_a_launch(fake_yade, legacy_scheme,
                                                                             monkeypatch, tmp_path):
    items = [("T", scene.make_spec("tension", seed=1, sigma_cn=1e6 * (i + 1))) for i in range(4)]
    monkeypatch.setattr(rp, "expand_spec", lambda spec_str, profile, seed: list(items))
    monkeypatch.setattr(rp, "_consolidator", lambda: None)
    out = tmp_path / "out"
    legacy_scheme.on()
    assert invoke_plan("--out", str(out)).exit_code == 0
    legacy_scheme.off()
    n = len(fake_yade.calls())
    legacy_folders = sorted(p.name for p in (out / "runs").iterdir())

    dry = json.loads(invoke_plan("--dry-run", "--json", "--out", str(out)).output)
    assert dry["done"] == 4 and dry["estimated_seconds"] == 0 and dry["packings_to_generate"] == 0
    assert sorted(p.name for p in (out / "runs").iterdir()) == legacy_folders  # a dry run moves nothing
    assert {r["key"] for r in dry["runs"]}.isdisjoint(legacy_folders)

    res = invoke_plan("--out", str(out))
    assert res.exit_code == 0, res.output
    assert "ran 0 runs" in res.output and "4 were already done" in res.output
    assert len(fake_yade.calls()) == n
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(r["key"] for r in dry["runs"])


def invoke_calibrate(*args):
    return CliRunner().invoke(cli, ["calibrate", *args, "--template-root", TEMPLATE_ROOT],
                              obj={"kinds": scene.KINDS})


def test_a_calibration_made_under_legacy_keys_is_done_in_its_dry_run_and_not_rerun(fake_yade, legacy_scheme,
                                                                                tmp_path):
    f, out = synthetic_yaml(tmp_path, TRUTH2, tolerance="1%"), str(tmp_path / "out")
    legacy_scheme.on()
    first = invoke_calibrate(f, "--out", out, "--json")
    assert first.exit_code == 0, first.output
    legacy_scheme.off()
    n = len(fake_yade.calls())
    d = json.loads(invoke_calibrate(f, "--out", out, "--dry-run", "--json").stdout)
    assert d["runs"]["candidates_done"] == d["runs"]["candidates"] == 6 and d["estimate_s"]["candidates"] == 0
    again = invoke_calibrate(f, "--out", out, "--json")
    assert again.exit_code == 0, again.output
    assert len(fake_yade.calls()) == n  # every run of the calibration was found, none launched
    assert json.loads(again.stdout)["final"] == json.loads(first.stdout)["final"]


def test_two_workers_adopt_a_shared_legacy_packing_once(fake_yade, legacy_scheme, tmp_path):
    from slt_cli.engine.executor import LocalExecutor, execute

    out = tmp_path / "out"
    specs = [scene.make_spec("tension", sigma_cn=1e6 * (i + 1)) for i in range(4)]
    legacy_scheme.on()
    runner.ensure_packing(specs[0], out, template_root=TEMPLATE_ROOT, kinds=scene.KINDS)
    legacy_scheme.off()
    with LocalExecutor(2) as ex:
        outcomes = execute([("T", s) for s in specs], out, ex, template_root=TEMPLATE_ROOT, kinds=scene.KINDS)
    assert all(o.result.ok for o in outcomes)
    assert launches(fake_yade) == {"packing": 1, "tension": 4}
    assert [p.name for p in (out / "packings").iterdir()] == [plan(specs[0]).packing.key]  # none left behind
