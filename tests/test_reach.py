"""The measured map of what the bond range reaches (calibrate/reach.py) and how calibration uses it."""

import math

import pytest

from slt_cli.calibrate import levers, reach

MAP = """profile,strength_ratio,bond_range,seeds,fc_over_sigma_t,fc_over_sigma_t_min,fc_over_sigma_t_max,sigma_t_factor,fc_factor,E_factor,nu,cost_factor
smoke,2.0,0.0,2,4.0,3.9,4.1,1.0,1.0,1.0,0.29,1.0
smoke,2.0,1.0,2,8.0,7.5,8.5,4.0,8.0,5.0,0.26,6.0
smoke,2.0,2.0,2,10.0,9.5,10.5,10.0,25.0,12.0,0.33,15.0
smoke,5.0,2.0,2,12.0,11.0,13.0,12.0,36.0,12.0,0.33,16.0
"""


@pytest.fixture
def measured(tmp_path, monkeypatch):
    path = tmp_path / "bond_range.csv"
    path.write_text(MAP)
    monkeypatch.setattr(reach, "MAP", path)


def test_the_plain_model_is_used_while_it_reaches_the_ratio(measured):
    c = reach.choose(5.0, "smoke", plain_reach=5.5)
    assert c.gamma == 0 and c.reachable and "bond range 0" in c.note(5.0)
    assert levers.auto_bond_range({"fc": 50e6, "sigma_t": 10e6}, "smoke") == 0.0


def test_the_smallest_bond_range_that_reaches_the_ratio_is_chosen(measured):
    # ln-interpolated between gamma 1 (8) and 2 (10): ln 9 lies at t = ln(9/8)/ln(10/8) = 0.528 -> 1.55
    c = reach.choose(9.0, "smoke", plain_reach=5.5)
    t = math.log(9 / 8) / math.log(10 / 8)
    assert c.reachable and c.gamma == pytest.approx(1.0 + t, abs=0.05) and c.ratio >= 9.0
    assert levers.auto_bond_range({"fc": 90e6, "sigma_t": 10e6}, "smoke") == c.gamma
    # the fast profile has no rows here: smoke's map stands in, and says so
    assert reach.choose(9.0, "fast", plain_reach=5.5).profile == "smoke"


def test_beyond_the_map_the_largest_ratio_is_named(measured):
    c = reach.choose(21.5, "smoke", plain_reach=5.5)
    assert not c.reachable and c.gamma == 2.0 and c.largest == 12.0 and c.largest_gamma == 2.0
    assert "falls short" in c.note(21.5) and "12" in c.note(21.5)


def test_the_candidates_are_scaled_by_the_measured_factors(measured):
    f = reach.factors(1.5, "smoke")
    # ln-linear between gamma 1 and 2: sigma_t 4 -> 10, fc 8 -> 25, E 5 -> 12
    assert f["sigma_t"] == pytest.approx(math.sqrt(40)) and f["fc"] == pytest.approx(math.sqrt(200))
    assert f["E"] == pytest.approx(math.sqrt(60))
    assert reach.factors(0.0, "smoke") == {"sigma_t": 1.0, "fc": 1.0, "E": 1.0}
    assert levers.gamma_max("smoke") == 2.0


def test_without_a_map_auto_keeps_its_measured_start(tmp_path, monkeypatch):
    monkeypatch.setattr(reach, "MAP", tmp_path / "none.csv")
    assert levers.auto_bond_range({"fc": 64e6, "sigma_t": 5.99e6}) == levers.AUTO_GAMMA
    assert levers.gamma_max("fast") == levers.GAMMA_LEVER_MAX


def test_a_long_bond_range_costs_what_the_map_measured(measured):
    # run time x6 at gamma 1 and x15 at 2 (the map's Brazilian and UCS pairs): a dry run estimates with it
    assert reach.cost_factor(0.0, "smoke") == 1.0
    assert reach.cost_factor(1.0, "smoke") == pytest.approx(6.0)
    assert reach.cost_factor(1.5, "smoke") == pytest.approx(math.sqrt(6.0 * 15.0))
    from slt_cli.engine import costs, scenes
    model = costs.CostModel({})
    plain, _ = model.run_cost(scenes.test_spec("ucs", profile="smoke"))
    far, how = model.run_cost(scenes.test_spec("ucs", {"bond_range": 1.0}, profile="smoke"))
    # the map's wall-time curve carries the CPU factor measured at gamma 1, and its shape in between
    assert far == pytest.approx(costs.GAMMA1_CPU_FACTOR["smoke"] * plain, rel=0.05) and "bond range 1" in how
    half, _ = model.run_cost(scenes.test_spec("ucs", {"bond_range": 0.5}, profile="smoke"))
    k = math.log(costs.GAMMA1_CPU_FACTOR["smoke"]) / math.log(6.0)
    assert half == pytest.approx(reach.cost_factor(0.5, "smoke") ** k * plain, rel=0.05) and plain < half < far


def test_the_analytic_mode_prints_the_start_the_simulation_runs(measured):
    # the sets --analytic shows after the bond range's rescaling are the ones the loop's candidates run
    from slt_cli import inputs, lookup, paths
    from slt_cli.calibrate import analytic, report, verify

    inp = inputs.load(paths.EXAMPLES / "sandstone.yaml")
    inp = inp.model_copy(update={"options": inp.options.model_copy(update={"profile": "smoke"})})
    start = analytic.calibrate_analytic(inp, lookup.load("paper"))
    gamma = start.start["bond_range"]
    assert gamma == levers.auto_bond_range({"fc": 64e6, "sigma_t": 5.99e6}, "smoke") > 0
    loop = verify.Verification(inp, start, verify.Settings(profile="smoke"))
    assert list(start.start["sets"].items()) == loop.candidates()
    f = reach.factors(gamma, "smoke")
    set1 = start.start["sets"]["set1"]
    assert set1["sigma_cn"] == pytest.approx(start.candidate("set1").sigma_cn / f["fc"], rel=1e-4)
    assert set1["E_c"] == pytest.approx(start.E_c / f["E"], rel=1e-4)
    text = report.render(start)
    assert f"starts at bond range {gamma:g}" in text and "E_c" in text.split("starts at bond range")[1]


RELATION = """profile,strength_ratio,fc_factor,sigma_t_factor,fc_over_sigma_t_factor
smoke,0.5,0.5,0.55,0.9091
smoke,1.0,0.8,0.9,0.8889
smoke,2.0,1.0,1.0,1.0
smoke,4.0,1.0,1.0,1.0
"""


@pytest.fixture
def relation(tmp_path, monkeypatch):
    path = tmp_path / "strength_ratio.csv"
    path.write_text(RELATION)
    monkeypatch.setattr(reach, "RATIO_CURVE", path)
    return reach.ratio_relation("smoke")


def test_the_ratio_is_read_off_the_relations_rising_branch(relation):
    # fc/sigma_t 0.909 at 0.5 and 0.889 at 1 (flat within FLAT: the foot), 1.0 from 2 on (the top)
    assert relation.branch(0.5) == (1.0, 2.0)
    assert relation.factor(1.0) == pytest.approx(0.8 / 0.9)
    # 6.25 % more fc/sigma_t than at 1: ln-linear between 1 (0.889) and 2 (1.0)
    t = math.log(1.0625) / math.log(0.9 / 0.8)
    assert relation.ratio_for(1.0, math.log(1.0625)) == pytest.approx(2 ** t)
    assert relation.ratio_for(1.0, 0.3) == 2.0            # beyond the top: the top
    assert relation.ratio_for(2.0, -0.3) == 1.0           # below the foot: the foot
    assert relation.ratio_for(2.0, 0.1) is None           # the top asked to rise: no ratio does it
    assert relation.ratio_for(0.5, -0.1) is None          # the foot asked to fall: nor here
    s = relation.slopes(1.0)  # chords over 1/sqrt 2 .. sqrt 2
    lo, hi = 2 ** -0.5, 2 ** 0.5
    # fc ln-linear in ln ratio: 0.5 at 0.5, 0.8 at 1, 1.0 at 2
    fc_lo = math.log(0.5) + (math.log(lo) - math.log(0.5)) / math.log(2) * math.log(0.8 / 0.5)
    fc_hi = math.log(0.8) + (math.log(hi) - math.log(1.0)) / math.log(2) * math.log(1.0 / 0.8)
    assert s["fc"] == pytest.approx((fc_hi - fc_lo) / math.log(2))
    assert relation.ln("fc", hi) == pytest.approx(fc_hi)


def test_the_measured_relation_is_flat_where_the_brazilian_follows_tau_cs():
    """The shipped relation (docs/strength-ratio-jacobian.md): below ~1 the Brazilian sigma_t follows the ratio
    as fc does, so fc/sigma_t hardly moves there; it rises by 10-20 % to its top at a ratio of 2-2.5."""
    for profile in ("smoke", "fast"):
        rel = reach.ratio_relation(profile)
        assert rel.profile == profile
        foot, top = rel.branch(0.5)
        assert 0.7 <= foot <= 1.3 and 2.0 <= top <= 2.5, (profile, foot, top)
        assert 1.1 <= rel.factor(top) / rel.factor(foot) <= 1.2
        s = rel.slopes(0.6)
        assert s["sigma_t"] > 0.5 and abs(s["fc"] - s["sigma_t"]) < 0.2, s
    assert reach.ratio_relation("paper").profile == "fast"


def test_without_the_relation_file_there_is_none(tmp_path, monkeypatch):
    monkeypatch.setattr(reach, "RATIO_CURVE", tmp_path / "none.csv")
    assert reach.ratio_relation("fast") is None


def test_a_bond_range_shifts_the_smoke_to_fast_bias_by_the_two_maps(tmp_path, monkeypatch):
    # fast measured at gamma 0 and 1 only: its factors over smoke's there, ln-interpolated in between
    path = tmp_path / "bond_range.csv"
    path.write_text(MAP + "fast,2.0,0.0,2,5.0,4.9,5.1,1.0,1.0,1.0,0.30,1.0\n"
                          "fast,2.0,1.0,2,10.0,9.5,10.5,5.0,10.0,7.0,0.24,7.0\n")
    monkeypatch.setattr(reach, "MAP", path)
    at1 = reach.profile_shift(1.0, "smoke", "fast")
    assert at1["sigma_t"] == pytest.approx(5.0 / 4.0) and at1["fc"] == pytest.approx(10.0 / 8.0)
    assert at1["E"] == pytest.approx(7.0 / 5.0) and at1["nu"] == pytest.approx((0.24 / 0.30) / (0.26 / 0.29))
    half = reach.profile_shift(0.5, "smoke", "fast")
    assert half["fc"] == pytest.approx(math.sqrt(10.0 / 8.0))  # not smoke's own curve at 0.5
    assert reach.profile_shift(0.0, "smoke", "fast") == {"sigma_t": 1.0, "fc": 1.0, "E": 1.0, "nu": 1.0}
    assert reach.profile_shift(1.0, "smoke", "smoke")["fc"] == 1.0
    # the approach's first bias is the gamma-0 pairs' times that shift
    from slt_cli.calibrate import approach as A
    from slt_cli.calibrate.levers import targets
    ts = targets({"sigma_t": 6e6, "fc": 64e6, "E": 9e9, "nu": 0.2, "triaxial": []}, ("E", "nu", "fc", "sigma_t"))
    b = A.start_bias(ts, {"fc": (0.88, "plan C")}, "smoke", "fast", gamma=1.0)
    assert b.factor("fc") == pytest.approx(0.88 * 1.25) and b.factor("sigma_t") == pytest.approx(1.25)
    assert "bond range 1" in b.how["fc"] and A.start_bias(ts, {}, "smoke", "fast").factor("E") == 1.0
