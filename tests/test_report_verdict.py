"""The report's verdict, sanity notes and envelope on hand-made report objects (calibrate/verdict.py,
sanity.py, figure.envelope_points): each case's numbers are chosen so the right answer is known."""

from __future__ import annotations

import copy
import math

import pytest

from slt_cli.calibrate import figure, markdown, sanity, verdict
from slt_cli.equations import mohr_coulomb_principal

TOL = 0.1


def target(kind, lab, sim, given_up=False, traded=False, spread=0.0):
    err = sim / lab - 1
    return {"kind": kind, "lab": lab, "simulated": sim, "error": err, "met": abs(err) <= TOL, "spread": spread,
            "given_up": given_up, "traded": traded, "why": "the loop's words"}


def granite(profile="fast", bond_range=0.0, stop="the step leads back to iter8: nothing left to gain"):
    """A granite-like report: fc/sigma_t 218/10 = 21.8 (far beyond any reach), sigma_t given up; the confined
    peak at 2 MPa (213) below the simulated UCS (218), as the issue's granite showed."""
    lab = {"sigma_t": 10e6, "fc": 218e6, "E": 60e9, "nu": 0.25,
           "triaxial": [{"confining": 2e6, "peak": 240e6}, {"confining": 10e6, "peak": 320e6}]}
    tg = {"E": target("E", 60e9, 61e9), "nu": target("nu", 0.25, 0.26), "fc": target("fc", 218e6, 218e6),
          "triaxial@2MPa": target("triaxial", 240e6, 213e6, traded=True),
          "triaxial@10MPa": target("triaxial", 320e6, 300e6),
          "sigma_t": target("sigma_t", 10e6, 40e6, given_up=True)}
    runs = {"brazilian seed 1": {"kind": "brazilian", "status": "ok", "size": [0.025, 0.025], "seed": 1,
                                 "macro": {"n_disks": 1600}, "path": None},
            "ucs seed 1": {"kind": "ucs", "status": "ok", "size": [0.025, 0.025], "seed": 1,
                           "macro": {"n_disks": 1550}, "path": None},
            "biaxial@2MPa seed 1": {"kind": "biaxial", "status": "ok", "size": [0.025, 0.05], "seed": 1,
                                    "macro": {"n_disks": 3000}, "path": None}}
    by_seed = {"1": {"fc": 216e6, "triaxial@2MPa": 210e6, "triaxial@10MPa": 296e6, "nu": 0.26},
               "2": {"fc": 220e6, "triaxial@2MPa": 216e6, "triaxial@10MPa": 304e6, "nu": 0.26}}
    return {"name": "granite", "lab": lab, "targets": tg, "converged": False, "stop_reason": stop,
            "settings": {"profile": profile, "tolerance": TOL, "bond_range": bond_range, "max_runs": 30,
                         "seeds": [1, 2], "seed": 1},
            "fc_over_sigma_t": {"text": "as simulated", "measured_range": [3.1, 5.4], "simulated": [
                {"set": "iter8", "strength_ratio": 2.0, "bond_range": bond_range, "fc_over_sigma_t": 5.4}]},
            "final": {"set": "iter8", "seeds": [1, 2], "simulated": {"fc": 218e6, "nu": 0.26},
                      "by_seed": by_seed, "micro": {},
                      "triaxial": [{"confining": 2e6, "sigma1_peak": 213e6}, {"confining": 10e6, "sigma1_peak": 300e6}]},
            "trials": [{"name": "iter8", "runs": runs, "seeds": [1, 2]}],
            "input": {"file": "rocks/granite.yaml"}, "report": {"json": "/x/out/calibrate/granite/fast/report.json"}}


def test_the_verdict_counts_targets_and_says_each_miss_in_plain_words():
    v = verdict.verdict(granite())
    assert v["met"] == 4 and v["total"] == 6
    assert v["headline"].startswith("4 of 6 targets met within ±10% (the mean of seeds 1, 2), set iter8; not met: "
                                    "σ1 at σ3 2 MPa (traded), σt (out of reach)")
    # the plain CBM at bond range 0: its reach and the rock's ratio, and the option that changes it
    st = v["missed"]["sigma_t"]
    assert "reaches fc/σt ≤ 5.5; your rock has 21.8" in st and "--bond-range auto" in st
    assert "traded" not in st and "nothing left to gain" not in st
    tri = v["missed"]["triaxial@2MPa"]
    assert tri.startswith("missed by -11.3%") and "no set met it together with E, ν, fc" in tri
    assert "put σ1 at σ3 2 MPa earlier there" in tri
    # fast -> a rerun with the bond range (a target out of reach has a fix); the file name only in report.md
    assert "`slt calibrate granite.yaml --profile fast --bond-range auto`" in v["next_step"]
    assert "`slt calibrate rocks/granite.yaml" in verdict.verdict(granite(), full=True)["next_step"]


def test_out_of_reach_even_with_a_bond_range_names_the_models_limit():
    doc = granite(bond_range="auto")
    doc["fc_over_sigma_t"]["measured_range"] = [3.1, 12.0]
    doc["fc_over_sigma_t"]["simulated"][0].update(bond_range=0.6, fc_over_sigma_t=12.0)
    st = verdict.reason(doc, "sigma_t")
    assert "this model reaches fc/σt ≤ 12 (at bond range γ 0.6); your rock has 21.8" in st
    assert "No lever of the contact-bond model closes that gap" in st


def test_a_confined_peak_lost_to_the_bond_range_says_so_with_both_slopes():
    # the sandstone at fast: gamma ~1 for sigma_t, sigma1 growing ~4x the lab's rate with sigma3
    doc = granite(bond_range="auto")
    doc["final"]["micro"] = {"bond_range": 0.97}
    doc["final"]["triaxial"] = [{"confining": 2e6, "sigma1_peak": 260e6, "peak_lab": 240e6},
                                {"confining": 10e6, "sigma1_peak": 480e6, "peak_lab": 320e6}]
    doc["targets"]["triaxial@10MPa"].update(simulated=480e6, error=0.5, met=False, given_up=True)
    model, lab = (verdict.mohr_coulomb([0, 2e6, 10e6], [218e6, y2, y10])[1] for y2, y10 in
                  ((260e6, 480e6), (240e6, 320e6)))
    tri = verdict.reason(doc, "triaxial@10MPa")
    assert f"σ1 grows {model:.3g} MPa per MPa of σ3 in the final set, {lab:.3g} in the lab" in tri
    assert "the peaks come before σt in options.priority" in tri and "options.bond_range: 0" in tri
    doc["final"]["micro"] = {"bond_range": 0.0}  # no bond range: not its doing
    assert "raises the confined strength" not in verdict.reason(doc, "triaxial@10MPa")


@pytest.mark.parametrize("profile, stop, fragment", [
    ("smoke", "converged", "this smoke profile only checks the pipeline"),
    ("fast", "converged", "`slt verify report.json --profile paper`"),
    ("paper", "converged", "`slt verify report.json --profile paper --seeds 5`"),
])
def test_next_step_per_profile_when_every_target_is_met(profile, stop, fragment):
    doc = granite(profile=profile, stop=stop)
    for t in doc["targets"].values():
        t.update(met=True, given_up=False, traded=False, error=0.0)
    v = verdict.verdict(doc)
    assert v["missed"] == {} and v["headline"].startswith("all 6 targets met") and fragment in v["next_step"]
    if profile == "smoke":
        assert "`slt calibrate granite.yaml --profile fast`" in v["next_step"]


def test_a_budget_stop_says_to_raise_the_budget():
    doc = granite(stop="run budget (30) reached: 28 runs used")
    doc["targets"]["triaxial@2MPa"]["traded"] = False
    assert "run budget ran out first; rerun with a larger --max-runs" in verdict.reason(doc, "triaxial@2MPa")
    assert "--max-runs 60" in verdict.verdict(doc)["next_step"]


def test_sanity_notes_catch_the_granites_confined_peak_below_its_ucs():
    notes = sanity.notes(granite())
    assert len(notes) == 1, notes
    assert notes[0].startswith("the simulated σ1 at σ3 2 MPa (213 MPa) is below the simulated UCS (218 MPa): the "
                               "biaxial specimen (25 × 50 mm) is not the UCS one (25 × 25 mm)")


def test_sanity_notes_nu_a_falling_envelope_and_too_few_disks():
    doc = granite(profile="paper")
    doc["final"]["simulated"]["nu"] = 0.55
    doc["final"]["by_seed"]["2"]["nu"] = -0.1
    doc["final"]["triaxial"][1]["sigma1_peak"] = 200e6
    text = " | ".join(sanity.notes(doc))
    assert "ν is outside 0-0.5 (mean 0.55, seed 2 -0.1)" in text
    assert "σ1 at σ3 10 MPa (200 MPa) is below the one at σ3 2 MPa (213 MPa)" in text
    # paper wants 5000 disks: every specimen is short of it
    assert "fewer disks than the paper profile's 5000: brazilian 1600 (25 × 25 mm), ucs 1550" in text
    assert sanity.notes({**granite(), "final": None}) == []


def test_the_verdict_opens_report_md_and_tables_say_seed_or_mean():
    doc = granite()
    doc.update(counts={"runs": 20, "budget": 30, "iterations": 8, "launched": 20, "cached": 0, "failed": 0},
               levers=[], events=[], iterations=[], runs=[], tables="paper", warnings=[])
    doc["settings"]["out"] = "out"
    doc["final"]["micro"] = {"rmin": 2e-4, "ratio": 1.67, "sigma_cn": 3e7, "tau_cs": 6e7, "kk": 2.0, "E_c": 5e10,
                             "mu": 1.0}
    doc["trials"][0].update(base=None, levers={}, failed=False, errors={"fc": 0.0})
    md = markdown.render(doc)
    lines = md.splitlines()
    assert lines[2] == "## Verdict" and lines[4].startswith("**4 of 6 targets met")
    head = md.split("## Summary")[0]
    assert "- **Next step**:" in head and "- **Check**: the simulated σ1 at σ3 2 MPa (213 MPa)" in head
    assert "| target | lab | simulated (mean of seeds 1, 2) | error | met |" in md
    assert "| set | values of |" in md and "| iter8 | mean of seeds 1, 2 |" in md


def test_envelope_points_are_the_lab_and_the_seed_mean_with_their_range():
    d = figure.envelope_points(granite())
    assert d["lab"] == [(0.0, 218e6), (2e6, 240e6), (10e6, 320e6)]
    assert d["model"] == [(0.0, 218e6, 2e6, 2), (2e6, 213e6, 3e6, 2), (10e6, 300e6, 4e6, 2)]
    # the model's line through its two confined peaks: slope (300 - 213)/8 = 10.875 = N_phi
    c, phi = d["model_mc"]
    n = math.tan(math.pi / 4 + phi / 2) ** 2
    assert n == pytest.approx(87 / 8) and 2 * c * math.sqrt(n) == pytest.approx(213e6 - 2e6 * 87 / 8)
    assert d["lab_mc"] == pytest.approx(mohr_coulomb_principal([0, 2e6, 10e6], [218e6, 240e6, 320e6]))
    no_tri = copy.deepcopy(granite())
    no_tri["lab"]["triaxial"] = []
    assert figure.envelope_points(no_tri) is None
