"""Plans A-I and BR as data: counts, distinct specs, SPEC parsing, bad files."""

from __future__ import annotations

import pytest

from slt_cli.engine import scenes
from slt_cli.engine.spec import canonical_json
from slt_cli.errors import InputError
from slt_cli.plans import definitions as d

# Ours; the paper's are A 280, B 252, C 30, D 392, E 18, F 40, G 90, H 24, I 24 (docs/plans.md says why
# E, H and I differ).
COUNTS = {"A": 280, "B": 252, "C": 30, "D": 392, "E": 15, "F": 40, "G": 90, "H": 21, "I": 27, "BR": 280}
PAPER = {"A": 280, "B": 252, "C": 30, "D": 392, "E": 18, "F": 40, "G": 90, "H": 24, "I": 24, "BR": None}


@pytest.mark.parametrize("plan", d.PLAN_NAMES)
def test_each_plan_expands_to_its_count_with_distinct_specs(plan):
    runs = d.expand(plan)
    assert len(runs) == COUNTS[plan]
    assert len({canonical_json(r.spec) for r in runs}) == len(runs)
    assert d.describe(plan)["paper_count"] == PAPER[plan]
    assert all(r.spec["kind"] == d.load_plan(plan).test for r in runs)


def test_paper_counts_met_except_documented_ones():
    differ = {p for p in PAPER if PAPER[p] is not None and PAPER[p] != COUNTS[p]}
    assert differ == {"E", "H", "I"}
    assert COUNTS["H"] + COUNTS["I"] == PAPER["H"] + PAPER["I"]


def test_range_is_the_union_of_its_plans():
    union = d.expand("A..I")
    assert [r.plan for r in union] == [p for p in "ABCDEFGHI" for _ in range(COUNTS[p])]
    by_plan = {(r.plan, canonical_json(r.spec)) for r in union}
    singles = {(p, canonical_json(r.spec)) for p in "ABCDEFGHI" for r in d.expand(p)}
    assert by_plan == singles
    assert len(d.expand("A,C,F")) == 280 + 30 + 40
    assert [p for p in d.parse_spec("c, a ,C..D,BR")] == ["C", "A", "D", "BR"]


@pytest.mark.parametrize("bad", ["", "Z", "A..", "I..A", "A..BR", "AB", "A;B"])
def test_bad_spec_is_one_line_input_error(bad):
    with pytest.raises(InputError) as err:
        d.expand(bad)
    assert "\n" not in str(err.value)


def test_specs_come_from_scenes_with_si_units_and_profile_seed():
    run = next(r for r in d.expand("D", profile="smoke", seed=3)
               if r.params["strength_ratio"] == 2 and r.params["kk"] == 5)
    by_hand = scenes.test_spec("ucs", {"rmin": 0.2e-3, "ratio": 1.67, "sigma_cn": 20e6, "tau_cs": 40e6,
                                       "kk": 5.0}, {}, profile="smoke", seed=3)
    assert run.spec == by_hand
    plan, spec = run  # the runner unpacks a run as (plan, spec)
    assert plan == "D" and spec is run.spec
    # mm -> m without binary noise, so keys match a hand-written 1.5e-4
    a = next(r for r in d.expand("A") if r.params["rmin_mm"] == 0.15)
    assert a.spec["micro"]["rmin"] == 1.5e-4


def test_grids_follow_the_tables_they_feed():
    c = d.expand("C")
    pairs = {(r.params["sigma_cn_MPa"], r.params["tau_cs_MPa"]) for r in c}
    assert all(t / s >= 0.25 for s, t in pairs) and (70, 70) not in pairs
    g = d.expand("G")
    assert {(r.params["sigma_cn_MPa"], r.params["tau_cs_MPa"]) for r in g} == pairs
    assert sorted({r.params["normal_stress_MPa"] for r in g}) == [1, 2, 3]
    dd = d.expand("D")
    per_ratio = {sr: len({(r.params["rmin_mm"], r.params["ratio"]) for r in dd
                          if r.params["strength_ratio"] == sr}) for sr in (0.5, 1, 2)}
    assert per_ratio == {0.5: 6, 1: 36, 2: 7}
    assert sorted({r.params["kk"] for r in dd}) == [1.5, 2, 3, 3.5, 5, 7, 9, 11]
    a = d.expand("A")
    assert len({(r.params["rmin_mm"], r.params["ratio"]) for r in a}) == 56
    assert all(r.spec["micro"]["tau_cs"] == 50e6 and r.spec["micro"]["kk"] == 3.5 for r in a)


def test_shared_center_runs_across_plans_have_one_spec():
    h = {canonical_json(r.spec) for r in d.expand("H") if r.params["mu"] == 1.7}
    i = {canonical_json(r.spec) for r in d.expand("I") if r.params["kk"] == 3.5}
    assert h == i and len(h) == 3


def test_bad_plan_files_name_the_file_and_field(tmp_path):
    (tmp_path / "A.yaml").write_text("plan: A\ntitle: t\ntest: tension\ncount: 2\n"
                                     "paper: {text: x}\nblocks:\n  - axes: {sigma_cn_MPa: [1, 2]}\n")
    assert len(d.expand_plan("A", folder=tmp_path)) == 2
    (tmp_path / "B.yaml").write_text("plan: B\ntitle: t\ntest: tension\ncount: 3\n"
                                     "paper: {text: x}\nblocks:\n  - axes: {sigma_cn_MPa: [1, 2]}\n")
    with pytest.raises(InputError, match=r"B.yaml: expands to 2 runs but says count: 3"):
        d.expand_plan("B", folder=tmp_path)
    (tmp_path / "C.yaml").write_text("plan: C\ntitle: t\ntest: tension\ncount: 2\n"
                                     "paper: {text: x}\nblocks:\n  - axes: {sigma_MPa: [1, 2]}\n")
    with pytest.raises(InputError, match=r"C.yaml: blocks.0.axes: unknown parameter 'sigma_MPa'"):
        d.expand_plan("C", folder=tmp_path)
    (tmp_path / "D.yaml").write_text("plan: D\ntitle: t\ntest: tension\ncount: 2\nextra: 1\n"
                                     "paper: {text: x}\nblocks: []\n")
    with pytest.raises(InputError, match=r"D.yaml: field extra"):
        d.expand_plan("D", folder=tmp_path)
    (tmp_path / "E.yaml").write_text("plan: [E\n")
    with pytest.raises(InputError, match=r"E.yaml: not valid YAML"):
        d.expand_plan("E", folder=tmp_path)


def test_plan_numerics_apply_at_their_profile_only(tmp_path):
    """numerics: {fast: ...} changes the fast runs (and their keys) and leaves every other profile's
    runs as a plan without the field has them (the smoke campaign's keys stay)."""
    from slt_cli.engine import runner
    body = "title: t\ntest: tension\ncount: 2\npaper: {text: x}\nblocks:\n  - axes: {sigma_cn_MPa: [1, 2]}\n"
    (tmp_path / "A.yaml").write_text("plan: A\n" + body)
    (tmp_path / "B.yaml").write_text("plan: B\nnumerics: {fast: {rate_factor: 2, post_peak: 0.8}}\n" + body)
    plain = {p: [runner.plan_run(r.spec).key for r in d.expand_plan("A", p, folder=tmp_path)]
             for p in ("smoke", "fast")}
    lever = {p: d.expand_plan("B", p, folder=tmp_path) for p in ("smoke", "fast")}
    assert [runner.plan_run(r.spec).key for r in lever["smoke"]] == plain["smoke"]
    assert all(r.spec["numerics"]["rate_factor"] == 2.0 and r.spec["numerics"]["post_peak"] == 0.8
               for r in lever["fast"])
    assert not set(runner.plan_run(r.spec).key for r in lever["fast"]) & set(plain["fast"])
    (tmp_path / "C.yaml").write_text("plan: C\nnumerics: {fast: {rate: 2}}\n" + body)
    with pytest.raises(InputError, match=r"C.yaml: field numerics: .*unknown numerics parameter 'rate'"):
        d.expand_plan("C", folder=tmp_path)
