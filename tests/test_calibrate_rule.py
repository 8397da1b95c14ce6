"""The adjusting rule (calibrate/adjust.py) on the paper's own table-14 simulations and on known macro laws."""

from __future__ import annotations

import math

import pytest

from slt_cli.calibrate import adjust
from slt_cli.calibrate.paper_case import table14

T = table14()
LAB = {"sigma_t": T["sandstone"]["sigma_t"]["value"], "fc": T["sandstone"]["ucs"]["value"],
       "E": T["sandstone"]["E"]["value"], "nu": T["sandstone"]["nu"]["value"]}


def paper_set(name: str) -> dict:
    row = T[name]
    micro = {k: row[k]["value"] for k in ("rmin", "ratio", "sigma_cn", "tau_cs", "kk", "E_c", "mu")}
    simulated = {"sigma_t": row["sigma_t"]["value"], "fc": row["ucs"]["value"], "E": row["E"]["value"],
                 "nu": row["nu"]["value"]}
    return {"name": name, "micro": micro, "simulated": simulated}


def test_table14_errors_are_reproduced():
    for name in ("set1", "set2", "set3"):
        errs = adjust.rel_errors(paper_set(name)["simulated"], LAB)
        for q, col in (("sigma_t", "sigma_t"), ("fc", "ucs"), ("E", "E"), ("nu", "nu")):
            assert errs[q] * 100 == pytest.approx(T[name][col]["error_pct"], abs=0.1), (name, q)


def test_rule_keeps_ratio_2_like_the_paper():
    base, why = adjust.choose_base([paper_set("set1"), paper_set("set2")], LAB)
    assert base["name"] == "set1" and adjust.strength_ratio(base["micro"]) == pytest.approx(2.0)
    assert why["sets"]["set1"]["fc_over_sigma_t"] == pytest.approx(50.69 / 4.77)
    assert why["sets"]["set1"]["score"] < why["sets"]["set2"]["score"]


@pytest.mark.parametrize("start", ["set1", "set2"])
def test_rule_lands_within_5_percent_of_the_papers_set3(start):
    """From set 1 (sigma_cn 34.9 -> sigma_t 4.77) or set 2 (51.2 -> 6.96), keeping ratio 2."""
    new, deriv = adjust.propose(paper_set(start), LAB, ratio=2.0)
    assert new["sigma_cn"] == pytest.approx(45e6, rel=0.05)
    assert new["tau_cs"] == pytest.approx(90e6, rel=0.05)
    assert new["tau_cs"] == pytest.approx(2 * new["sigma_cn"], rel=1e-3)
    assert new["sigma_cn"] == pytest.approx(44e6, rel=0.01)  # the brief's 34.9*5.99/4.77, 51.2*5.99/6.96
    assert new["E_c"] == pytest.approx(14.165e9 * 9.195 / 9.005, rel=1e-3)
    assert new["kk"] == 2.172  # kk untouched unless asked
    assert any("eq. 11" in s for s in deriv["steps"])


def test_kk_correction_from_the_simulated_nu():
    # set 3: nu 0.234 at kk 2.172 -> h_U = ((kk-1)/nu - 1)/kk; then eq. 19 for the lab's 0.226
    eq16 = {"e_U": 0.422, "f_U": 2.453, "g_U": 2.274}
    new, deriv = adjust.propose(paper_set("set3"), LAB, adjust_kk=True, eq16=eq16)
    h = (1.172 / 0.234 - 1) / 2.172
    assert deriv["h_U_effective"] == pytest.approx(h)
    assert new["kk"] == pytest.approx(1.226 / (1 - h * 0.226), rel=1e-3)
    assert new["kk"] < 2.172  # nu too high -> smaller kk (eq. 19 grows with kk)
    # the new (kk, h_U) reproduce the lab's nu through eq. 19
    assert (new["kk"] - 1) / (h * new["kk"] + 1) == pytest.approx(0.226, rel=1e-3)
    shape = lambda kk: 0.422 + 2.453 / (kk + 2.274)  # noqa: E731
    assert new["E_c"] == pytest.approx(14.165e9 * 9.195 / 8.972 * shape(2.172) / shape(new["kk"]), rel=1e-3)


def _model(micro: dict) -> dict:
    """Synthetic macro laws of the paper's form: sigma_t = 0.42 RR... (K_B 0.42), fc from eqs. 12/13."""
    RR = 1 / (1 + micro["ratio"])
    kk = micro["kk"]
    fc = min(micro["sigma_cn"] * (1 - RR) * (1.635 + 1.448 / (kk - 1)),
             micro["tau_cs"] * RR * (3.095 + 0.257 * (kk + 1)))
    return {"sigma_t": micro["sigma_cn"] * RR * 0.42, "fc": fc,
            "E": 2 * micro["E_c"] * RR * (0.422 + 2.453 / (kk + 2.274)) * 0.97,
            "nu": (kk - 1) / (1.9 * kk + 1)}


def test_rule_converges_on_known_macro_laws():
    truth = {"rmin": 2e-4, "ratio": 2.0, "sigma_cn": 40e6, "tau_cs": 80e6, "kk": 2.172, "E_c": 12e9, "mu": 1.7}
    lab = _model(truth)
    sets = []
    for name, scn, tcs in (("a", 30e6, 60e6), ("b", 55e6, 55e6)):
        micro = dict(truth, sigma_cn=scn, tau_cs=tcs, E_c=14e9)
        sets.append({"name": name, "micro": micro, "simulated": _model(micro)})
    base, _ = adjust.choose_base(sets, lab)
    assert base["name"] == "a"
    current, n = base, 0
    while not adjust.within(adjust.rel_errors(current["simulated"], lab), 0.01):
        micro, _ = adjust.propose(current, lab, ratio=2.0)
        current, n = {"name": f"it{n}", "micro": micro, "simulated": _model(micro)}, n + 1
        assert n <= 2
    assert current["micro"]["sigma_cn"] == pytest.approx(40e6, rel=1e-3)
    assert current["micro"]["E_c"] == pytest.approx(12e9, rel=1e-3)


def test_within_and_worst_need_every_checked_quantity():
    assert not adjust.within({"sigma_t": 0.0, "fc": 0.0}, 0.1)  # E missing
    assert adjust.within({"sigma_t": 0.05, "fc": -0.1, "E": 0.0}, 0.1)
    assert math.isinf(adjust.worst({"sigma_t": 0.0}))
    assert adjust.worst({"sigma_t": 0.05, "fc": -0.2, "E": 0.0}) == pytest.approx(0.2)


def test_propose_needs_sigma_t_and_e():
    s = paper_set("set1")
    s["simulated"].pop("sigma_t")
    with pytest.raises(ValueError, match="set1"):
        adjust.propose(s, LAB)


def _power_model(micro: dict) -> dict:
    """sigma_t and fc sublinear in sigma_cn (what small real specimens show), E linear in E_c."""
    return {"sigma_t": 2.0e6 * (micro["sigma_cn"] / 1e7) ** 0.6, "fc": 20e6 * (micro["sigma_cn"] / 1e7) ** 0.8,
            "E": 0.65 * micro["E_c"], "nu": 0.25}


def _iterate(lab, first, target, n_max=6, tol=0.01):
    hist, current = [first], first
    for n in range(n_max):
        if all(abs(e) <= tol for q, e in adjust.rel_errors(current["simulated"], lab).items()
               if q in ({"sigma_t": ("sigma_t",), "fc": ("fc",), "both": ()}[target] + ("E",))):
            return current, n
        micro, d = adjust.propose(current, lab, target=target, history=hist)
        current = {"name": f"it{n}", "micro": micro, "simulated": _power_model(micro)}
        hist.append(current)
    return current, n_max


def test_secant_exponent_replaces_eq11_after_two_sets():
    truth = {"rmin": 2e-4, "ratio": 2.0, "sigma_cn": 30e6, "tau_cs": 60e6, "kk": 2.0, "E_c": 12e9, "mu": 1.7}
    lab = _power_model(truth)
    first_micro = dict(truth, sigma_cn=10e6, tau_cs=20e6, E_c=10e9)
    first = {"name": "c", "micro": first_micro, "simulated": _power_model(first_micro)}
    end, n = _iterate(lab, first, "sigma_t")
    assert end["micro"]["sigma_cn"] == pytest.approx(30e6, rel=0.01) and n <= 3
    assert end["micro"]["E_c"] == pytest.approx(12e9, rel=1e-3)
    # eq. 11's exponent alone (no history) would overshoot the sublinear law
    alone, _ = adjust.propose(first, lab)
    assert alone["sigma_cn"] < 30e6 * 0.7


def test_fc_and_both_targets():
    base = paper_set("set1")
    by_fc, d = adjust.propose(base, LAB, target="fc")
    assert by_fc["sigma_cn"] == pytest.approx(34.896e6 * 64 / 50.69, rel=1e-4)
    both, d = adjust.propose(base, LAB, target="both")
    assert both["sigma_cn"] == pytest.approx(34.896e6 * math.sqrt(64 / 50.69 * 5.99 / 4.77), rel=1e-4)
    assert set(d["strength_factors"]) == {"sigma_t", "fc"}
    with pytest.raises(ValueError, match="unknown strength target"):
        adjust.propose(base, LAB, target="E")


def test_one_step_is_clamped():
    base = paper_set("set1")
    base["simulated"] = dict(base["simulated"], sigma_t=0.5e6, E=500e9)  # a broken run's numbers
    new, d = adjust.propose(base, LAB)
    assert new["sigma_cn"] == pytest.approx(3 * 34.896e6, rel=1e-4) and d["clamped"]["sigma_cn"]
    assert new["E_c"] == pytest.approx(0.5 * 14.165e9, rel=1e-4) and d["clamped"]["E_c"]
    assert any("clamped" in s for s in d["steps"])


def test_ratio_gap_explains_a_model_whose_fc_over_sigma_t_misses_the_lab():
    # YADE's sandstone sets (fast profile): fc/sigma_t 4.3-5.0 at strength ratios 1 and 2, lab 10.7
    lab = {"sigma_t": 5.99e6, "fc": 64e6}
    sets = [{"micro": {"sigma_cn": 33.4e6, "tau_cs": 66.9e6}, "simulated": {"sigma_t": 12.31e6, "fc": 52.95e6}},
            {"micro": {"sigma_cn": 45.9e6, "tau_cs": 45.9e6}, "simulated": {"sigma_t": 11.90e6, "fc": 59.24e6}}]
    why = adjust.ratio_gap(sets, lab, 0.1)
    assert why is not None and "below the lab's 10.7" in why and "1, 2" in why
    # a model that can reach the lab's ratio needs no explanation
    sets[1]["simulated"] = {"sigma_t": 6.0e6, "fc": 62e6}
    assert adjust.ratio_gap(sets, lab, 0.1) is None
    assert adjust.ratio_gap([], lab, 0.1) is None
