"""The calibration solver on synthetic models with known answers (no YADE): tests/synthetic_rock.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slt_cli.calibrate.levers import (
    N_PHI_RATIO_SLOPE, clip_jacobian, levers, seed_jacobian, targets, to_micro, to_x,
)
from slt_cli.calibrate.loop import make_solver, run_loop
from slt_cli.calibrate.solver import Point, Solver

from simulated_lab import mean_lab
from synthetic_rock import COEFS, TRUTH, MeasuredRatioModel, Model, calibrate, evaluator, sandstone_like, start_for


@pytest.fixture(autouse=True)
def _no_measured_map(monkeypatch, tmp_path):
    """The synthetic models have their own bond-range laws: the shipped map of YADE's must not apply."""
    from slt_cli.calibrate import reach
    monkeypatch.setattr(reach, "MAP", tmp_path / "no-map.csv")


@pytest.mark.parametrize("truth", [
    TRUTH,
    {**TRUTH, "sigma_cn": 25e6, "tau_cs": 30e6, "kk": 3.0, "E_c": 8e9, "mu": 0.6},   # shear branch
    {**TRUTH, "sigma_cn": 60e6, "tau_cs": 150e6, "kk": 1.6, "E_c": 30e9, "mu": 2.5},
])
def test_round_trip_meets_every_target_within_the_budget(truth):
    model = Model(noise=0.02)
    lab = model.lab(truth)
    solver, res = calibrate(model, lab, tolerance=0.05)
    assert res.converged, (res.stop_reason, res.log[-1])
    assert res.runs <= 30
    fin = res.final
    assert fin.seeds == (1, 2)
    for t in solver.targets:
        assert abs(t.error(fin.values[t.name])) <= 0.05, t.name
    assert solver.given_up == {}


class RatioSlopeModel(Model):
    """YADE's CBM as measured at smoke (levers.N_PHI_RATIO_SLOPE): the biaxial peaks' slope in sigma3 rises
    with tau_cs/sigma_cn (log-log 0.5) and mu barely moves it (held inert here)."""

    def macro(self, m, seed):
        v = super().macro({**m, "mu": 1.0}, seed)
        fc0, n = v["tx"](0.0), (v["tx"](1e6) - v["tx"](0.0)) / 1e6
        k = (m["tau_cs"] / m["sigma_cn"] / 2.0) ** 0.5
        return {**v, "tx": lambda s3: fc0 + s3 * n * k}


def test_a_triaxial_slope_set_by_the_strength_ratio_is_met_with_mu_inert(monkeypatch):
    truth = {**TRUTH, "sigma_cn": 20e6, "tau_cs": 60e6, "kk": 3.5, "E_c": 8e9, "mu": 1.2}  # ratio 3
    model = RatioSlopeModel(noise=0.02)
    solver, res = calibrate(model, model.lab(truth), tolerance=0.05)
    assert res.converged and res.runs <= 30, (res.stop_reason, res.log[-1])
    assert res.final.micro["tau_cs"] / res.final.micro["sigma_cn"] > 2.5
    # seeded as the paper has it (N_phi from mu alone), the ratio stays near the candidates' 2 and the
    # 6 MPa peak misses (measured: 8.9 % off the 5 % tolerance after 26 runs)
    monkeypatch.setattr("slt_cli.calibrate.levers.N_PHI_RATIO_SLOPE", 0.0)
    solver, res = calibrate(RatioSlopeModel(noise=0.02), model.lab(truth), tolerance=0.05)
    assert not res.converged


@pytest.mark.parametrize("truth, salt", [
    ({**TRUTH, "sigma_cn": 60e6, "tau_cs": 180e6, "kk": 3.5, "mu": 1.7}, 0),   # ratio 3
    ({**TRUTH, "sigma_cn": 25e6, "tau_cs": 50e6, "kk": 3.5, "mu": 0.6}, 1),    # ratio 2
])
def test_a_rock_at_ratio_2_or_3_keeps_its_ratio_and_its_sigma_t(truth, salt):
    """Issue 26 at fast: a rock whose true tau_cs/sigma_cn is 2 or 3, its lab the mean of three specimens.
    One set's fc/sigma_t scatters by the seed about as much as the ratio moves it (+12-16 % from the foot to
    the top of the measured relation), so the candidates' secants (ratios 1 and 2) can point the wrong way;
    the ratio step reads the ratio off the relation from every set run so far."""
    model = MeasuredRatioModel("fast", noise=0.04, salt=salt)
    lab = mean_lab([model.lab(truth, seed=s) for s in (7, 8, 9)])
    solver, res = calibrate(model, lab, profile="fast")
    assert res.converged and res.runs <= 30, (res.stop_reason, solver.given_up)
    assert solver.given_up == {}
    ratios = [p.micro["tau_cs"] / p.micro["sigma_cn"] for p in solver.points]
    assert min(ratios) >= 0.75, ratios
    # as before the measured relation (table 7's slopes, sigma_t's 0): the ratio runs to its lower bound in
    # the first iteration and stays there, where fc/sigma_t is at the relation's foot; mu climbs, a target
    # is given up and the budget ends the search
    model = MeasuredRatioModel("fast", noise=0.04, salt=salt)
    solver, res = calibrate(model, lab)
    ratios = [p.micro["tau_cs"] / p.micro["sigma_cn"] for p in solver.points[3:]]
    assert not res.converged and max(ratios) <= 0.6 and solver.given_up, (ratios, solver.given_up)
    assert max(p.micro["mu"] for p in solver.points) > 2 * truth["mu"]


def test_the_ratio_step_sets_the_ratio_from_fc_over_sigma_t_before_the_peaks():
    truth = {**TRUTH, "sigma_cn": 60e6, "tau_cs": 180e6, "kk": 3.5, "mu": 1.7}
    model = MeasuredRatioModel("fast", noise=0.04)
    lab = mean_lab([model.lab(truth, seed=s) for s in (7, 8, 9)])
    solver, res = calibrate(model, lab, profile="fast")
    step = next(e for e in solver.events if e.startswith("strength ratio "))
    assert "the lab's fc/sigma_t is +" in step and "before the peaks and mu" in step, step
    first = res.log[1]
    assert first["stage"] == "iteration 1"
    assert first["micro"]["tau_cs"] / first["micro"]["sigma_cn"] == pytest.approx(solver.relation.branch(0.5)[1],
                                                                                  rel=0.01)
    assert solver.ratio_steps == 1
    # the measured relation seeds the ratio's entries of fc and sigma_t
    start = start_for(lab)[0][1]
    act = levers(start, triaxial=True)
    tg = targets(lab, ("fc", "sigma_t"))
    J = seed_jacobian(start, tg, act, COEFS, relation=solver.relation)
    slopes = solver.relation.slopes(start["tau_cs"] / start["sigma_cn"])
    j = [lv.name for lv in act].index("strength_ratio")
    assert J[0, j] == pytest.approx(slopes["fc"]) and J[1, j] == pytest.approx(slopes["sigma_t"])


def test_exact_model_recovers_the_micro_parameters():
    # without the triaxial targets: by eq. 26 with table 13's coefficients mu barely moves tan(phi) near
    # 1.7, so mu is not identifiable to 0.2 % (the round trips above meet the peaks within 5 %)
    model = Model(noise=0.0)
    solver, res = calibrate(model, model.lab(TRUTH), names=("E", "nu", "fc", "sigma_t"), tolerance=0.002,
                            max_iter=12, budget=80)
    assert res.converged, res.stop_reason
    m = res.final.micro
    for k in ("sigma_cn", "E_c", "kk"):
        assert m[k] == pytest.approx(TRUTH[k], rel=0.01), k


def test_an_unreachable_sigma_t_is_given_up_and_the_rest_is_met():
    model, lab = sandstone_like()
    solver, res = calibrate(model, lab, bond_range=0.0)
    assert not res.converged
    assert set(solver.given_up) == {"sigma_t"}, solver.given_up
    fin = res.final
    for t in solver.targets:
        if t.name != "sigma_t":
            assert abs(t.error(fin.values[t.name])) <= 0.1, (t.name, fin.values[t.name] / t.lab)
    assert t.name == "sigma_t" and fin.values["sigma_t"] / lab["sigma_t"] > 1.3
    assert res.runs <= 30


def test_bond_range_auto_starts_or_is_freed_only_when_needed_and_lowers_the_sigma_t_error():
    model, lab = sandstone_like()
    s0, r0 = calibrate(model, lab, bond_range=0.0)
    sa, ra = calibrate(model, lab, bond_range="auto")
    # the lab's fc/sigma_t 10.7 is beyond what gamma 0 reaches: auto starts at AUTO_GAMMA
    assert "bond_range" not in sa.frozen and any("bond range started at 0.25" in e for e in sa.events)
    # the bond range brings sigma_t closer in the runs (the final set keeps the kept targets first), and
    # sigma_t is given up on a run made where the model put its best, not on the prediction alone
    e0 = min(abs(p.values["sigma_t"] / lab["sigma_t"] - 1) for p in s0.points if "sigma_t" in p.values)
    ea = min(abs(p.values["sigma_t"] / lab["sigma_t"] - 1) for p in sa.points if "sigma_t" in p.values)
    assert ea < e0 - 0.05, (e0, ea)  # this model's fc/sigma_t grows by exp(0.8 gamma): 1.38 at the lever's 0.4
    assert "shown by" in sa.given_up["sigma_t"] and "sigma_t" in sa.probes
    for t in sa.targets:
        if t.name != "sigma_t":
            assert abs(t.error(ra.final.values[t.name])) <= 0.1, t.name
    # fc/sigma_t 5 is not beyond it from the outset, but beyond this model at gamma 0: freed by the analysis
    s5, _ = calibrate(model, {**lab, "sigma_t": lab["fc"] / 5}, bond_range="auto")
    assert "bond_range" not in s5.frozen and any("bond range freed" in e for e in s5.events)
    # a reachable rock (fc/sigma_t 5.1 here: below the threshold, met by this model at gamma 0) never frees it
    model = Model(k_b=1.4)
    s, r = calibrate(model, model.lab(TRUTH), bond_range="auto")
    assert r.converged and "bond_range" in s.frozen and r.final.micro.get("bond_range", 0.0) == 0.0


def test_a_given_up_target_never_discards_another_targets_best_set():
    lab = {"sigma_t": 6e6, "fc": 64e6, "E": 9e9, "nu": 0.2, "triaxial": []}
    tg = targets(lab, ("E", "nu", "fc", "sigma_t"))
    start = {"sigma_cn": 40e6, "tau_cs": 80e6, "E_c": 10e9, "kk": 2.0, "mu": 1.7}
    act = levers(start, triaxial=False)
    s = Solver(tg, act, seed_jacobian(start, tg, act, COEFS), 0.1)
    x = to_x(start, act)
    meets_fc = Point("a", start, x, {"sigma_t": 12e6, "fc": 65e6, "E": 9e9, "nu": 0.2})
    # fc -10.6 %, just beyond the tolerance, and sigma_t close: on a sum of squares with the given-up
    # target weighted in, "b" would win
    close_st = Point("b", start, x + 0.1, {"sigma_t": 6.5e6, "fc": 57.2e6, "E": 9e9, "nu": 0.2})
    s.add(meets_fc)
    s.add(close_st)
    s.given_up = {"sigma_t": "out of reach"}
    assert s.final().name == "a"
    assert s.best().name == "a"  # nor as the base of the next step
    # and among sets meeting every kept target, the given-up one's error breaks the tie
    better_st = Point("c", start, x + 0.2, {"sigma_t": 10e6, "fc": 66e6, "E": 9.1e9, "nu": 0.2})
    s.add(better_st)
    assert s.final().name == "c"


def test_seed_jacobian_follows_the_slt_relations():
    lab = {"sigma_t": 6e6, "fc": 64e6, "E": 9e9, "nu": 0.226, "triaxial": [{"confining": 6e6, "peak": 95e6}]}
    tg = targets(lab, ("E", "nu", "fc", "triaxial", "sigma_t"))
    start = {"sigma_cn": 40e6, "tau_cs": 80e6, "E_c": 10e9, "kk": 2.172, "mu": 1.7}
    act = levers(start, triaxial=True, bond_range=True)
    J = seed_jacobian(start, tg, act, COEFS)
    col = {lv.name: j for j, lv in enumerate(act)}
    row = {t.name: i for i, t in enumerate(tg)}
    assert J[row["sigma_t"], col["sigma_cn"]] == 1.0 and J[row["E"], col["E_c"]] == 1.0
    assert J[row["fc"], col["strength_ratio"]] == 0.0  # tensile branch at ratio 2: fc set by sigma_cn
    kk = 2.172
    assert J[row["nu"], col["kk"]] == pytest.approx(kk / (kk - 1) - 1.927 * kk / (1.927 * kk + 1))
    assert J[row["E"], col["kk"]] < 0 and J[row["fc"], col["kk"]] < 0  # eqs. 16 and 12
    assert 0 < J[row["triaxial@6MPa"], col["sigma_cn"]] < 1 and J[row["triaxial@6MPa"], col["mu"]] > 0
    assert J[row["fc"], col["bond_range"]] > J[row["sigma_t"], col["bond_range"]] > 0
    # the peak's confined share rises with the strength ratio even where fc does not (N_PHI_RATIO_SLOPE)
    share = J[row["triaxial@6MPa"], col["sigma_cn"]]
    assert J[row["triaxial@6MPa"], col["strength_ratio"]] == pytest.approx((1 - share) * N_PHI_RATIO_SLOPE)
    clipped = clip_jacobian(J * 10, tg, act)
    assert clipped[row["sigma_t"], col["sigma_cn"]] == 1.5 and np.abs(clipped).max() <= 4


def test_to_micro_keeps_the_strength_ratio_and_rounds():
    start = {"rmin": 2e-4, "ratio": 2.0, "sigma_cn": 40e6, "tau_cs": 80e6, "E_c": 10e9, "kk": 2.0, "mu": 1.7}
    act = levers(start, triaxial=True, bond_range=True)
    x = to_x(start, act)
    assert x[-1] == 0.0  # no bond range in the start: gamma 0
    x[0] += math.log(1.5)
    x[-1] = 0.3
    m = to_micro(x, act, start)
    assert m["sigma_cn"] == 60e6 and m["tau_cs"] == 120e6 and m["bond_range"] == 0.3 and m["rmin"] == 2e-4


def test_a_failed_set_shrinks_the_step_and_never_becomes_the_answer():
    # the model 'diverges' (the run fails) at the second iteration, as YADE did at gamma 1.0
    model, lab = sandstone_like()
    cands = start_for(lab)
    solver = make_solver(lab, ("E", "nu", "fc", "triaxial", "sigma_t"), cands[0][1], COEFS, 0.1, bond_range="auto")
    box = [solver]
    good = evaluator(model, box)
    failed = []

    def evaluate(name, micro, *, base, seeds, full):
        p = good(name, micro, base=base, seeds=seeds, full=full)
        if name == "iter2":
            p.values, p.failed = {}, "diverged: a disk left the specimen"
            failed.append(name)
        return p

    res = run_loop(solver, evaluate, cands, seeds=(1, 2), max_iter=8, budget=30,
                   cost=lambda full, n: n * (2 + (2 if full else 0)))
    assert failed, "the test needs a failed set"
    assert res.final is not None and not res.final.failed and res.final.name not in failed
    assert res.runs <= 30
    for t in solver.targets:
        if t.name != "sigma_t":
            assert abs(t.error(res.final.values[t.name])) <= 0.1, t.name


def test_the_final_set_is_judged_on_every_seed():
    # seed 2 of every set is 15 % weaker: a set that looked best on seed 1 is replicated, and the report's
    # final set is one with the mean over both seeds, never a one-seed set compared with a mean
    class Noisy(Model):
        def macro(self, m, seed):
            v = super().macro(m, seed)
            return {**v, "fc": v["fc"] * (0.85 if seed == 2 else 1.0)}

    model = Noisy()
    solver, res = calibrate(model, model.lab(TRUTH), names=("E", "nu", "fc"), tolerance=0.05)
    assert res.final.seeds == (1, 2) and res.runs <= 30
    assert res.final.values["fc"] == pytest.approx(np.mean([model.macro(res.final.micro, s)["fc"] for s in (1, 2)]))
    # the first set meeting every target on seed 1 misses fc on the mean (-7.5 %); the offset it measures
    # lets the next one-seed sets aim above the lab, and the calibration converges on the mean
    stages = [e["stage"] for e in res.log]
    assert "replicate" in stages and stages.index("replicate") < len(stages) - 2
    assert solver.seed_offsets()["fc"] == pytest.approx(math.log(0.925), abs=1e-6)
    assert res.converged and abs(solver.targets[2].error(res.final.values["fc"])) <= 0.05


class FirstReplicateWeak(Model):
    """Seed 2 of the first set run on it is 25 % weaker in fc, of every other set as strong as seed 1: an
    offset that does not hold from one set to the next (as at smoke)."""

    def __init__(self, factor=0.75):
        super().__init__(scale=1.0)  # the analytic candidates meet fc on seed 1
        self.factor, self.weak = factor, None

    def macro(self, m, seed):
        v = super().macro(m, seed)
        if seed == 2:
            self.weak = self.weak or round(m["sigma_cn"])
            if round(m["sigma_cn"]) == self.weak:
                v = {**v, "fc": v["fc"] * self.factor}
        return v


@pytest.mark.parametrize("factor, last_chance", [(0.75, True), (1.0, False)])
def test_the_budgets_last_runs_give_the_best_one_seed_set_its_mean(factor, last_chance):
    # no iteration (max_iter 0), fc within 5 %: set1 meets on seed 1, is replicated and misses on its mean
    # (-12.5 %); with that offset the brazilian candidate (+6.2 % on seed 1) is taken for the best, is
    # replicated and misses (+6.2 %); the runs left then replicate set2, the best on its own seed (0 %),
    # which meets on the mean.  A final set that meets every target spends nothing more.
    model = FirstReplicateWeak(factor)
    lab = model.lab(TRUTH)
    solver, res = calibrate(model, lab, names=("fc",), tolerance=0.05, max_iter=0)
    replicated = [e["set"] for e in res.log if e["stage"] == "replicate"]
    assert res.converged and res.runs <= 30
    if last_chance:
        assert replicated == ["set1", "brazilian", "set2"] and res.final.name == "set2"
        assert solver.point("set1").values["fc"] < 0.9 * lab["fc"] < 1.05 * lab["fc"] < solver.point(
            "brazilian").values["fc"]
    else:
        assert replicated == ["set1"] and res.final.name == "set1"


def _seeded_solver(lab, names, triaxial=False):
    """A solver on ``lab``'s targets ``names``, its Jacobian seeded at a fixed start: (solver, targets,
    start, levers, start's x)."""
    tg = targets(lab, names)
    start = {"sigma_cn": 40e6, "tau_cs": 80e6, "E_c": 10e9, "kk": 2.0, "mu": 1.7}
    act = levers(start, triaxial=triaxial)
    return Solver(tg, act, seed_jacobian(start, tg, act, COEFS), 0.1), tg, start, act, to_x(start, act)


def test_a_one_seed_set_is_judged_as_its_mean_would_be():
    # the sets run on both seeds show seed 2's packing 10 % weaker in fc: a set run on seed 1 only is
    # ranked (and a converged stop judged) with that offset, so a seed-1 set at +8 % is not "met"
    lab = {"sigma_t": 6e6, "fc": 64e6, "E": 9e9, "nu": 0.2, "triaxial": []}
    s, tg, start, _, x = _seeded_solver(lab, ("E", "nu", "fc"))
    both = Point("a", start, x, {"fc": 57e6, "E": 9e9, "nu": 0.2}, seeds=(1, 2),
                 per_seed={1: {"fc": 60e6, "E": 9e9, "nu": 0.2}, 2: {"fc": 54e6, "E": 9e9, "nu": 0.2}})
    one = Point("b", start, x + 0.1, {"fc": 64e6, "E": 9e9, "nu": 0.2}, seeds=(1,), per_seed={1: {"fc": 64e6}})
    s.add(both)
    s.add(one)
    assert s.seed_offsets()["fc"] == pytest.approx(math.log(57 / 60))
    fc = [t.name for t in tg].index("fc")
    assert s.residuals(one)[fc] == pytest.approx(math.log(64 / 64 * 57 / 60))
    assert s.residuals(both)[fc] == pytest.approx(math.log(57 / 64))  # a mean is taken as it is
    assert s.kept_met(one) and not s.kept_met(both)


def test_the_secant_update_fits_only_the_levers_that_move_a_target():
    # E scatters between sets that differ in sigma_cn and mu only (seed noise): the update must not learn
    # "sigma_cn moves E" (a step would then trade E for a strength target); kk's effect on E it may learn
    lab = {"sigma_t": 6e6, "fc": 64e6, "E": 9e9, "nu": 0.2, "triaxial": [{"confining": 6e6, "peak": 95e6}]}
    s, tg, start, act, x = _seeded_solver(lab, ("E", "nu", "fc", "triaxial"), triaxial=True)
    col = {lv.name: j for j, lv in enumerate(act)}
    vals = {"E": 9e9, "nu": 0.2, "fc": 64e6, "triaxial@6MPa": 90e6}
    s.add(Point("a", start, x, vals))
    dx = np.zeros(len(act))
    dx[col["sigma_cn"]], dx[col["mu"]] = 0.3, 0.2
    s.add(Point("b", start, x + dx, {**vals, "E": 7.5e9, "nu": 0.17, "fc": 80e6, "triaxial@6MPa": 110e6}))
    dx = np.zeros(len(act))
    dx[col["kk"]] = 0.3
    s.add(Point("c", start, x + dx, {**vals, "E": 8.2e9}))
    s.update_jacobian(s.point("a"))
    row = {t.name: i for i, t in enumerate(tg)}
    for lever in ("sigma_cn", "strength_ratio", "mu"):
        assert s.J[row["E"], col[lever]] == 0.0 and s.J[row["nu"], col[lever]] == 0.0, lever
    assert s.J[row["fc"], col["E_c"]] == 0.0 and s.J[row["triaxial@6MPa"], col["E_c"]] == 0.0
    assert s.J[row["fc"], col["sigma_cn"]] > 0.5 and s.J[row["E"], col["kk"]] < -0.2


def _two_target_solver(sigma_t_error, scatter, seeds=(1, 2)):
    # fc and sigma_t move only together (one lever, slope 1): the best compromise splits the ln error
    lab = {"sigma_t": 6e6, "fc": 64e6, "E": 9e9, "nu": 0.2, "triaxial": []}
    tg = targets(lab, ("fc", "sigma_t"))
    start = {"sigma_cn": 40e6, "tau_cs": 80e6, "E_c": 10e9, "kk": 2.0, "mu": 1.7}
    act = levers(start, triaxial=False, kk_free=False)
    s = Solver(tg, act, np.zeros((2, len(act))), 0.1)
    s.J0[:, 0] = 1.0
    s.J = s.J0.copy()
    vals = {"fc": 64e6, "sigma_t": 6e6 * (1 + sigma_t_error)}
    per = {1: {k: v * (1 + scatter) for k, v in vals.items()}, 2: {k: v * (1 - scatter) for k, v in vals.items()}}
    base = Point("base", start, to_x(start, act), vals, seeds=seeds, per_seed={k: per[k] for k in seeds})
    s.add(base)
    return s, base


@pytest.mark.parametrize("sigma_t_error, scatter, given_up", [
    (0.30, 0.10, False),   # each left ~14 % off: within the tolerance plus twice smoke's 10 % seed scatter
    (0.30, 0.0, True),     # the same without scatter: beyond the tolerance, given up as before
    (1.00, 0.10, True),    # each ~41 % off: beyond any scatter
])
def test_a_target_is_given_up_only_beyond_the_measured_seed_scatter(sigma_t_error, scatter, given_up):
    s, base = _two_target_solver(sigma_t_error, scatter)
    assert s.seed_scatter() == pytest.approx([math.log(1 + scatter)] * 2)
    given = s._give_up(base, s.residuals(base))
    assert ("sigma_t" in given) is given_up and "fc" not in given


def test_nothing_is_given_up_for_good_before_the_seed_scatter_is_measured():
    s, base = _two_target_solver(1.0, 0.0, seeds=(1,))
    assert s.seed_scatter() is None
    assert "sigma_t" in s.analyse(base).given_up and s.sticky == {}
    s, base = _two_target_solver(1.0, 0.0)
    assert "sigma_t" in s.analyse(base).given_up and s.sticky == {}  # a prediction only: not for good
    s.given_up = s.analyse(base).given_up
    probe = s.propose()
    assert probe.probe == "sigma_t"  # one set runs where the model puts sigma_t's best
    s.add(Point("probe", base.micro, probe.x, {"fc": 64e6, "sigma_t": 11e6}, base="base", seeds=(1, 2),
                per_seed=base.per_seed))
    why = s.analyse(base).given_up["sigma_t"]
    assert "sigma_t" in s.sticky and "shown by probe" in why and "+83%" in why


def test_a_miss_within_the_seeds_spread_says_so():
    from types import SimpleNamespace as NS

    from slt_cli.calibrate.summary import targets_table
    lab = {"sigma_t": 6e6, "fc": 64e6, "E": 9e9, "nu": 0.2, "triaxial": []}
    tg = targets(lab, ("E", "fc", "sigma_t"))
    # fc +12 % with the seeds 64.0 and 79.4 MPa (spread ±10.7 %): beyond 10 % by less than the spread;
    # sigma_t +30 % with seeds 1 % apart: a plain miss
    fin = Point("iter3", {}, np.zeros(1), {"E": 9e9, "fc": 71.7e6, "sigma_t": 7.8e6}, seeds=(1, 2),
                spread={"E": 0.0, "fc": 7.7e6, "sigma_t": 0.039e6})
    v = NS(s=NS(tolerance=0.1), solver=NS(targets=tg, given_up={}, traded={}), names=["E", "fc", "sigma_t"])
    res = NS(final=fin, stop_reason="run budget (30) reached")
    out = targets_table(v, res, None)
    assert out["E"]["met"] and out["E"]["why"] == "within ±10%"
    assert out["fc"]["why"].startswith("missed by +12%, less beyond the tolerance than its seeds' spread (±10.7%")
    assert out["fc"]["why"].endswith("; run budget (30) reached")
    assert out["sigma_t"]["why"] == "missed by +30%: run budget (30) reached"
    # a target the solver gave up during the search but the final set meets is met, not given up (a round
    # trip's report said both)
    v.solver.given_up = {"E": "predicted +15% at best", "sigma_t": "predicted +30% at best"}
    out = targets_table(v, res, None)
    assert out["E"]["met"] and not out["E"]["given_up"] and out["sigma_t"]["given_up"]


def test_when_no_set_meets_every_target_the_final_set_follows_the_priority():
    # a smoke round trip: iter2 met E, fc (and the peaks) and missed sigma_t by +20 %; iter3 brought
    # sigma_t to +5 % by missing fc by -12 %.  The worst excess alone picks iter3; the priority (sigma_t
    # last) picks iter2 and says sigma_t was traded.  A one-seed set never enters the choice.
    from types import SimpleNamespace as NS

    from slt_cli.calibrate.summary import targets_table
    lab = {"sigma_t": 10e6, "fc": 50e6, "E": 9e9, "nu": 0.2, "triaxial": []}
    s, _, start, _, x = _seeded_solver(lab, ("E", "fc", "sigma_t"))

    def pt(name, fc, st, seeds=(1, 2)):
        vals = {"E": 9e9, "fc": fc, "sigma_t": st}
        return Point(name, start, x, vals, seeds=seeds, per_seed={k: vals for k in seeds})

    s.add(pt("iter2", 50.5e6, 12.0e6))
    s.add(pt("iter3", 44.0e6, 10.5e6))
    s.add(pt("iter4", 50e6, 10e6, seeds=(1,)))  # meets all on one seed: not a mean
    assert min((p for p in s.points if len(p.seeds) == 2), key=s.rank).name == "iter3"
    assert s.final(seeds=2).name == "iter3" and s.traded == {}  # the loop's own choices: the minimax
    fin = s.final(seeds=2, by_priority=True)
    assert fin.name == "iter2" and set(s.traded) == {"sigma_t"}
    assert "together with E, fc" in s.traded["sigma_t"]
    v = NS(s=NS(tolerance=0.1), solver=s, names=["E", "fc", "sigma_t"])
    out = targets_table(v, NS(final=fin, stop_reason="run budget (30) reached"), None)
    assert out["fc"]["met"] and not out["sigma_t"]["met"]
    assert out["sigma_t"]["why"].startswith("missed by +20%, traded by priority (E, fc, sigma_t): no set run")
    s.add(pt("iter5", 50e6, 10.2e6))  # a set meeting every target: nothing is traded
    assert s.final(seeds=2, by_priority=True).name == "iter5" and s.traded == {}


def test_a_lever_on_its_bound_in_the_final_set_is_a_warning():
    from slt_cli.calibrate.summary import at_bounds
    start = {"sigma_cn": 25e6, "tau_cs": 12.5e6, "E_c": 9e9, "kk": 3.5, "mu": 5.0, "bond_range": 0.36}
    act = levers(start, triaxial=True, bond_range=True)
    fin = Point("iter3", start, to_x(start, act), {}, seeds=(1, 2))
    out = at_bounds(act, fin)
    assert len(out) == 2, out  # mu at 5.0 (upper) and tau_cs/sigma_cn at 0.5 (lower)
    assert any(w.startswith("the final set's mu 5 is at its upper bound (0.1-5)") for w in out)
    assert any("strength_ratio 0.5 is at its lower bound" in w for w in out)
    assert at_bounds(act, Point("a", {**start, "mu": 1.7, "tau_cs": 40e6}, np.zeros(1), {})) == []
    assert at_bounds(act, None) == []
    # gamma 0 is the plain CBM, frozen or freed: no bound worth a warning
    plain = Point("b", {**start, "mu": 1.7, "tau_cs": 40e6, "bond_range": 0.0}, np.zeros(1), {})
    assert at_bounds(act, plain) == [] and at_bounds(act, plain, frozen={"bond_range"}) == []


def _batches(model, lab, parallel, tolerance=0.02, budget=60):
    """(result, batches of runs): every evaluate_many call is one batch (its runs at once on the workers)."""
    cands = start_for(lab)
    solver = make_solver(lab, ("E", "nu", "fc", "triaxial", "sigma_t"), cands[0][1], COEFS, tolerance, bond_range=0.0)
    ev = evaluator(model, [solver])
    batches = []

    def many(sets, *, seeds, full):
        batches.append((len(sets), tuple(seeds)))
        return [ev(name, micro, base=base, seeds=seeds, full=full) for name, micro, base in sets]

    def counted(name, micro, *, base, seeds, full):
        batches.append((1, tuple(seeds)))
        return ev(name, micro, base=base, seeds=seeds, full=full)

    res = run_loop(solver, counted, cands, seeds=(1, 2), max_iter=8, budget=budget,
                   cost=lambda full, n: n * (2 + (2 if full else 0)), parallel=parallel, evaluate_many=many)
    return solver, res, batches


@pytest.mark.parametrize("kw", [dict(scale=1.5, k_b=0.6, biaxial_factor=0.8), dict(scale=0.7, k_b=1.1)])
@pytest.mark.parametrize("truth", [
    {**TRUTH, "sigma_cn": 25e6, "tau_cs": 30e6, "kk": 3.0, "E_c": 8e9, "mu": 0.6},
    {**TRUTH, "sigma_cn": 60e6, "tau_cs": 150e6, "kk": 1.6, "E_c": 30e9, "mu": 2.5},
])
def test_spare_workers_run_an_iteration_on_every_seed_and_save_batches(truth, kw):
    lab = Model(**kw).lab(truth)
    _, one, b1 = _batches(Model(**kw), lab, parallel=1)
    solver, two, b2 = _batches(Model(**kw), lab, parallel=2)
    assert one.converged and two.converged
    # the candidates are one batch; parallel 1 is then the sequential loop: one set a batch, the first seed
    assert b1[0] == (3, (1,)) and b2[0] == (3, (1,))
    assert all(n == 1 for n, _ in b1[1:]) and (1, (1,)) in b1[1:]
    # two slots and two seeds: each later set runs on both seeds at once, so no replicate stage
    assert b2[1:] and all(s == (1, 2) for _, s in b2[1:])
    assert not [x for x in two.log if x["stage"] == "replicate"]
    assert len(b2) < len(b1)
    assert two.final.seeds == (1, 2)
    for t in solver.targets:
        assert abs(t.error(two.final.values[t.name])) <= 0.02, t.name


def test_spare_slots_beyond_the_seeds_run_several_step_lengths():
    kw = dict(scale=1.5, k_b=0.6, biaxial_factor=0.8)
    truth = {**TRUTH, "sigma_cn": 60e6, "tau_cs": 150e6, "kk": 1.6, "E_c": 30e9, "mu": 2.5}
    solver, res, batches = _batches(Model(**kw), Model(**kw).lab(truth), parallel=4)
    assert res.converged
    iters = [x for x in res.log if x["stage"].startswith("iteration")]
    first = [x["set"] for x in iters if x["stage"] == "iteration 1"]
    assert first == ["iter1", "iter1.2"] and (2, (1, 2)) in batches
    a, b = (solver.point(n) for n in first)
    assert np.abs(a.x - b.x).max() > 0.005  # two different step lengths, not the same set twice
