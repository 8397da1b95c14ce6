"""scenes: spec normalization, profiles and specimen sizes, the loading-rate rule, contexts that render."""

import math
import re

import pytest

from slt_cli.engine import scenes, templates
from slt_cli.engine.kinds import KINDS
from slt_cli.engine.spec import run_key
from slt_cli.errors import InputError

KIND_NAMES = KINDS.names


def test_spec_fills_defaults_and_keeps_its_keys():
    s = scenes.test_spec("ucs", profile="smoke")
    assert set(s) == {"kind", "profile", "seed", "micro", "loading", "numerics", "scene"}
    assert s["scene"]["width"] == 0.01 and s["scene"]["transits_to_peak"] == scenes.TRANSITS_TO_PEAK
    assert s["micro"]["rmin"] == 2e-4 and s["micro"]["kk"] == 3.5 and s["micro"]["damping"] == 0.7
    assert s["loading"]["aspect"] == 1.0 and scenes.test_spec("tension")["loading"]["aspect"] == 2.0
    assert s["numerics"] == {"dt_safety": 0.7, "rate_factor": 1.0, "post_peak": 0.7}
    # same content, other order: same key
    a = scenes.test_spec("ucs", micro={"kk": 2.0, "mu": 1.0})
    b = scenes.test_spec("ucs", micro={"mu": 1.0, "kk": 2.0})
    assert run_key(a, "h") == run_key(b, "h")


@pytest.mark.parametrize("bad, match", [
    (dict(kind="triax"), "unknown test"),
    (dict(kind="ucs", profile="huge"), "unknown profile"),
    (dict(kind="ucs", micro={"Ec": 1e10}), "unknown micro-parameter 'Ec'"),
    (dict(kind="ucs", micro={"ratio": 0.5}), "micro.ratio"),
    (dict(kind="ucs", micro={"E_c": -1.0}), "micro.E_c"),
    (dict(kind="ucs", micro={"porosity": 0.6}), "micro.porosity"),
    (dict(kind="shear", loading={"normal_stress": -1e6}), "loading.normal_stress"),
    (dict(kind="ucs", numerics={"post_peak": 1.5}), "numerics.post_peak"),
])
def test_bad_specs_name_the_field(bad, match):
    with pytest.raises(InputError, match=match):
        scenes.test_spec(**bad)


def test_paper_profile_has_the_paper_sizes():
    # section 2.2: tension 50 x 100 mm, UCS and direct shear 50 x 50 mm
    assert scenes.specimen_size(scenes.test_spec("tension", profile="paper")) == (0.05, 0.1)
    assert scenes.specimen_size(scenes.test_spec("ucs", profile="paper")) == (0.05, 0.05)
    assert scenes.specimen_size(scenes.test_spec("shear", profile="paper")) == (0.05, 0.05)
    assert scenes.specimen_size(scenes.test_spec("brazilian", profile="paper")) == (0.05, 0.05)
    # 50 x 100 mm UCS on request
    assert scenes.specimen_size(scenes.test_spec("ucs", profile="paper", loading={"aspect": 2})) == (0.05, 0.1)


def test_profiles_grow_and_keep_the_radii():
    n = {p: scenes.estimated_disks(scenes.test_spec("ucs", profile=p)) for p in scenes.PROFILES}
    assert 200 <= n["smoke"] <= 800 and 1500 <= n["fast"] <= 5000 and n["paper"] > 8000
    for p in scenes.PROFILES:
        assert scenes.packing_spec(scenes.test_spec("ucs", profile=p))["rmin"] == 2e-4


def test_big_disks_grow_the_specimen_not_shrink_the_count():
    s = scenes.test_spec("ucs", profile="smoke", micro={"ratio": 8.0})
    w, h = scenes.specimen_size(s)
    assert w > 0.01 and scenes.estimated_disks(s) >= scenes.MIN_DISKS["smoke"] - 5


def test_loading_rate_meets_the_quasi_static_criterion():
    for kind in KIND_NAMES:
        for profile in scenes.PROFILES:
            s = scenes.test_spec(kind, profile=profile, loading={"confining": 1e6, "normal_stress": 1e6})
            rate = scenes.loading_rate(s)
            # the estimated peak strain takes TRANSITS_TO_PEAK wave transits
            transits = rate["eps_peak_est"] / rate["strain_rate"] / rate["transit_time"]
            assert transits == pytest.approx(scenes.TRANSITS_TO_PEAK)
            assert rate["velocity"] == pytest.approx(rate["strain_rate"] * rate["loaded_length"])
    s = scenes.test_spec("ucs", profile="fast")
    half = scenes.test_spec("ucs", profile="fast", numerics={"rate_factor": 0.5})
    assert scenes.loading_rate(half)["velocity"] == pytest.approx(0.5 * scenes.loading_rate(s)["velocity"])


def test_wave_speed_is_the_bulk_one():
    s = scenes.test_spec("ucs")
    m = s["micro"]
    E = m["E_c"] / (1 + m["ratio"]) * scenes.K_E_ESTIMATE
    assert scenes.loading_rate(s)["wave_speed"] == pytest.approx(math.sqrt(E / (m["density"] * (1 - m["porosity"]))))


def test_a_rule_change_changes_the_key(monkeypatch):
    before = run_key(scenes.test_spec("ucs"), "h")
    monkeypatch.setattr(scenes, "TRANSITS_TO_PEAK", 2 * scenes.TRANSITS_TO_PEAK)
    assert run_key(scenes.test_spec("ucs"), "h") != before


def test_template_for_each_test_and_the_packing():
    for kind in KIND_NAMES:
        assert scenes.SCENES.template_for(scenes.test_spec(kind)) == f"{kind}.py.j2"
    assert scenes.SCENES.template_for({"kind": "packing"}) == "packing.py.j2"


def test_packing_spec_is_shared_by_tests_of_the_same_specimen():
    # the Brazilian disc of the smoke profile is carved from the UCS smoke square
    b = scenes.packing_spec(scenes.test_spec("brazilian", profile="smoke"))
    u = scenes.packing_spec(scenes.test_spec("ucs", profile="smoke"))
    assert b == u and b["kind"] == "packing"
    assert scenes.packing_spec(scenes.test_spec("ucs", micro={"kk": 1.0})) == scenes.packing_spec(
        scenes.test_spec("ucs"))  # stiffness does not change the geometry


@pytest.mark.parametrize("kind", KIND_NAMES)
def test_context_renders_every_template(kind, tmp_path):
    s = dict(scenes.test_spec(kind, profile="smoke", loading={"confining": 1e6, "normal_stress": 2e6}),
             packing_key="p" * 16)
    name = scenes.SCENES.template_for(s)
    th = templates.template_hash(name)
    out = str(tmp_path / "result.h5")
    ctx = scenes.context(s, output=out, packing_path="/abs/packing.h5", run_key="k" * 16, template_hash=th)
    text = templates.render(name, ctx)
    lines = text.splitlines()
    assert lines[0].startswith("# slt-spec: {") and lines[1] == f"# slt-output: {out}"
    assert '"packing_key":"pppppppppppppppp"' in lines[0]
    compile(text, name, "exec")  # valid Python
    assert set(re.findall(r"gravity=\([^)]*\)", text)) <= {"gravity=(0, 0, 0)"}  # no gravity anywhere
    assert "GravityEngine" not in text and "Recorder" not in text
    assert "momentRotationLaw=True" not in text
    assert "PACKING = \"/abs/packing.h5\"" in text


def test_only_the_walls_a_test_needs():
    def render(kind):
        s = dict(scenes.test_spec(kind, profile="smoke"), packing_key="p")
        name = scenes.SCENES.template_for(s)
        ctx = scenes.context(s, output="/o/r.h5", packing_path="/p.h5", run_key="k", template_hash="h")
        body = templates.render(name, ctx)
        return re.split(r"\n# ---- (?!_)", body, maxsplit=1)[1]  # the test's own part (after the includes)
    assert 'set_up(walls=walls_on("bottom", "top"))' in render("ucs")
    assert 'set_up(walls=walls_on("bottom", "top", "left", "right"))' in render("biaxial")
    assert "set_up()" in render("tension") and "set_up(carve=carve_disc)" in render("brazilian")
    assert "walls_on" not in render("tension") + render("brazilian") + render("shear")
    assert render("shear").count("box((") == 6


def test_hex_packing_rules():
    s = scenes.test_spec("tension", profile="smoke", packing="hex")
    assert s["packing"] == "hex" and s["micro"]["ratio"] == 1.0
    assert scenes.packing_spec(s)["lattice"] == "hex"
    assert "packing" not in scenes.test_spec("ucs", profile="smoke")      # random: keys unchanged
    with pytest.raises(InputError, match="ratio"):
        scenes.test_spec("ucs", packing="hex", micro={"ratio": 1.67})
    with pytest.raises(InputError, match="brazilian"):
        scenes.test_spec("brazilian", packing="hex")
