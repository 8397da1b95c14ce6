"""Each CBM rule on two disks, in real YADE (yade_templates/two_disk.py.j2).

One rendered script runs every case (~1 s of stepping plus YADE's import); the tests read its HDF5.
Disk 1 (R2 = 0.3 mm) is moved kinematically against disk 0 (R1 = 0.2 mm) by du per step, du = 1e-3
of the tensile break displacement, so a strength is hit to within one increment.
"""

from __future__ import annotations

import math
import subprocess

import h5py
import numpy as np
import pytest

from slt_cli.engine.spec import canonical_json
from slt_cli.engine.templates import render, template_hash
from slt_cli.equations import THICKNESS
from yade_helpers import yade_or_skip

pytestmark = pytest.mark.yade

SPEC = {"kind": "two_disk", "r1": 2e-4, "r2": 3e-4, "E_c": 1e10, "kk": 3.5, "sigma_cn": 2e7,
        "tau_cs": 5e7, "mu": 0.5, "density": 2650.0}
A = 2 * min(SPEC["r1"], SPEC["r2"]) * 1.0            # eq. 3, t = 1 m
KN = SPEC["E_c"] * A / (SPEC["r1"] + SPEC["r2"])     # eq. 5
KS = KN / SPEC["kk"]
FN_MAX = SPEC["sigma_cn"] * A
FS_MAX = SPEC["tau_cs"] * A


@pytest.fixture(scope="module")
def res(tmp_path_factory):
    profile = yade_or_skip()
    folder = tmp_path_factory.mktemp("two_disk")
    out = folder / "result.h5"
    script = folder / "script.py"
    script.write_text(render("two_disk.py.j2", {"spec_json": canonical_json(SPEC), "output": str(out),
                                                "template_hash": template_hash("two_disk.py.j2"),
                                                "thickness": THICKNESS}))
    proc = subprocess.run(profile.command(script), env=profile.env(), cwd=folder, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    with h5py.File(out) as f:
        assert f.attrs["status"] == "ok", f.attrs["reason"]
        data = {name: ({k: f[name][k][...] for k in f[name]}, dict(f[name].attrs)) for name in f}
        data["_attrs"] = dict(f.attrs)
    return data


def test_script_uses_eq5_stiffness(res):
    assert res["_attrs"]["kn"] == pytest.approx(KN, rel=1e-12)
    assert res["_attrs"]["ks"] == pytest.approx(KS, rel=1e-12)


def test_normal_force_is_kn_times_displacement_in_tension_and_compression(res):
    d, _ = res["normal"]
    m = np.abs(d["un"]) > 0.5 * res["_attrs"]["du"]
    assert (d["un"][m] < 0).any() and (d["un"][m] > 0).any()   # both signs were visited
    np.testing.assert_allclose(d["fn"][m] / d["un"][m], KN, rtol=1e-9)
    assert (d["bonded"] == 1).all()


def test_shear_force_is_ks_times_displacement(res):
    d, _ = res["shear"]
    m = d["us"] > 5 * res["_attrs"]["du"]
    np.testing.assert_allclose(d["fs"][m] / d["us"][m], KS, rtol=1e-4)


def test_tensile_break_at_sigma_cn_times_area(res):
    d, _ = res["tension_break"]
    assert d["bonded"][-1] == 0 and d["alive"][-1] == 0      # broke, and the contact is gone
    peak = -d["fn"][d["bonded"] == 1].min()
    # the last intact step is within one increment (KN*du = 1e-3 FN_MAX) below the strength
    assert FN_MAX * (1 - 1.5e-3) <= peak <= FN_MAX


@pytest.mark.parametrize("label", ["m05", "0", "p1", "p3"])
def test_shear_break_at_tau_cs_times_area_whatever_the_normal_force(res, label):
    d, attrs = res["shear_break_" + label]
    intact = d["bonded"] == 1
    assert not intact[-1], "the bond did not break in shear"
    k = np.flatnonzero(intact)[-1]
    # the normal force at the break is the pre-load (tension < 0 here for m05)
    assert d["fn"][k] == pytest.approx(attrs["f0"], abs=0.1 * FN_MAX)
    assert FS_MAX * (1 - 2e-4) <= d["fs"][k] <= FS_MAX


def test_bond_carries_compression_beyond_its_strengths(res):
    d, attrs = res["shear_break_p3"]
    assert attrs["f0"] > FN_MAX and d["fn"][: attrs["n_pre"]].max() >= 0.99 * attrs["f0"]
    assert (d["bonded"][: attrs["n_pre"]] == 1).all()


def test_after_shear_break_friction_is_mu_fn_and_no_tension(res):
    d, attrs = res["friction"]
    n_break, n_slide = int(attrs["n_break"]), int(attrs["n_slide"])
    assert d["bonded"][n_break - 1] == 0
    sliding = slice(n_break + 2, n_slide)
    np.testing.assert_allclose(d["fs"][sliding] / d["fn"][sliding], SPEC["mu"], rtol=1e-9)
    pull = slice(n_slide, None)
    assert d["fn"][pull].min() >= 0.0                 # a broken contact never pulls
    assert d["alive"][-1] == 0                          # and it is removed once the disks separate


def test_new_contact_gets_cbm_stiffness_from_the_hook(res):
    fixed, _ = res["new_contact_fixed"]
    raw, _ = res["new_contact_raw"]
    on = fixed["alive"] == 1
    assert on.sum() > 10
    np.testing.assert_allclose(fixed["kn"][on][1:], KN, rtol=1e-12)
    np.testing.assert_allclose(fixed["ks"][on][1:], KS, rtol=1e-12)
    # force continuous through the fix: fn/un reaches KN on the steps after it
    late = np.flatnonzero(on)[-20:]
    np.testing.assert_allclose(fixed["fn"][late] / fixed["un"][late], KN, rtol=0.05)
    # YADE's own Ip2 (per-disk young E_c*T/R): kn = E_c*T, here (R1+R2)/(2 min R) = 1.25 times eq. 5
    on_raw = raw["alive"] == 1
    np.testing.assert_allclose(raw["kn"][on_raw], KN * 1.25, rtol=1e-12)
    assert (raw["bonded"][on_raw] == 0).all()           # contacts made after bonding are not bonds


def test_critical_dt_is_below_the_exact_two_body_limit(res):
    _, attrs = res["dt"]
    exact = attrs["exact_normal"]                        # 2 sqrt(m_red / kn)
    assert 0.8 * exact < attrs["critical_dt"] <= exact
    assert math.isfinite(attrs["critical_dt"])


def test_gap_bond_is_stress_free_where_made_and_breaks_at_sigma_cn_a(res):
    d, attrs = res["gap_bond"]
    assert attrs["n_bonds"] == 1
    assert d["un"][0] == pytest.approx(-attrs["gap"], rel=1e-9)      # the disks did not touch
    assert abs(d["fn"][0]) < 1e-6 * FN_MAX                            # no force where bonded
    m = (d["bonded"] == 1) & (np.arange(len(d["un"])) > 0)
    np.testing.assert_allclose(d["fn"][m] / (d["un"][m] + attrs["gap"]), KN, rtol=1e-6)
    assert FN_MAX * (1 - 1.5e-3) <= -d["fn"][d["bonded"] == 1].min() <= FN_MAX
    assert d["bonded"][-1] == 0


@pytest.mark.parametrize("name, mode", [("tension_break", "broken_normal"), ("shear_break_m05", "broken_shear"),
                                        ("shear_break_0", "broken_shear"), ("shear_break_p1", "broken_shear"),
                                        ("friction", "broken_shear"), ("normal", "intact")])
def test_bond_state_counts_breaks_by_mode(res, name, mode):
    _, attrs = res[name]
    counts = {k: int(attrs[k]) for k in ("intact", "broken_normal", "broken_shear")}
    assert counts == {k: int(k == mode) for k in counts}, counts


def test_contact_made_in_the_first_step_after_bonding_is_fixed(res):
    d, attrs = res["new_contact_first_step"]
    assert attrs["n_fixed"] == 1
    assert d["kn"][0] == pytest.approx(KN * 1.25) and d["kn"][1] == pytest.approx(KN, rel=1e-12)
    assert d["fn"][1] == pytest.approx(d["fn"][0], rel=1e-9)          # force continuous through the fix
