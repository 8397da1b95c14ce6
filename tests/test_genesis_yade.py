"""Specimen genesis in real YADE: porosity, radii, coordination after bonding, reproducibility, no socket.

Budget: two genesis runs of an 8 x 8 mm specimen (~240 disks, ~1 s of stepping each) and one bonding
script, about 10 s in all on one free core.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import time

import h5py
import numpy as np
import pytest

from slt_cli.engine import genesis
from slt_cli.engine.identity import plan_packing
from slt_cli.engine.templates import environment, render
from slt_cli.equations import THICKNESS
from yade_helpers import packing_context, yade_or_skip

pytestmark = pytest.mark.yade

SPEC = genesis.packing_spec(width=8e-3, height=8e-3, rmin=0.2e-3, ratio=1.67, seed=7)


def _sockets(pid: int) -> list[str]:
    out = []
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:"):
                out.append(link)
    except FileNotFoundError:
        pass
    return out


def _genesis(folder, profile, watch_sockets=False, spec=SPEC):
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / "packing.h5"
    script = folder / "script.py"
    script.write_text(render("packing.py.j2", packing_context(spec, str(out))))
    proc = subprocess.Popen(profile.command(script), env=profile.env(), cwd=folder,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = []
    if watch_sockets:
        while proc.poll() is None:
            seen += _sockets(proc.pid)
            time.sleep(0.05)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr[-2000:]
    return out, stdout, seen


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    profile = yade_or_skip()
    base = tmp_path_factory.mktemp("genesis")
    first = _genesis(base / "a", profile, watch_sockets=True)
    second = _genesis(base / "b", profile)
    return profile, base, first, second


def _read(path):
    with h5py.File(path) as f:
        return {k: f["disks/" + k][...] for k in ("x", "y", "r")}, dict(f.attrs)


def test_genesis_opens_no_socket(runs):
    _, _, (path, stdout, seen), _ = runs
    assert seen == [], seen
    assert "slt-genesis:" in stdout


def test_porosity_hits_the_target_within_one_disk(runs):
    _, _, (path, _, _), _ = runs
    disks, attrs = _read(path)
    assert attrs["status"] == "ok"
    area = SPEC["width"] * SPEC["height"]
    porosity = 1 - np.sum(np.pi * disks["r"] ** 2) / area
    assert attrs["porosity"] == pytest.approx(porosity, rel=1e-12)
    one_disk = math.pi * (SPEC["rmin"] * SPEC["ratio"]) ** 2 / area
    assert abs(porosity - SPEC["porosity"]) <= one_disk


def test_radii_in_range_and_disks_in_the_box(runs):
    _, _, (path, _, _), _ = runs
    disks, attrs = _read(path)
    r = disks["r"]
    assert r.min() >= SPEC["rmin"] and r.max() <= SPEC["rmin"] * SPEC["ratio"]
    assert attrs["n_disks"] == len(r) > 150
    # the walls push back on overlaps of ~1% of R at most
    assert (disks["x"] - r >= -0.05 * r).all() and (disks["x"] + r <= SPEC["width"] + 0.05 * r).all()
    assert (disks["y"] - r >= -0.05 * r).all() and (disks["y"] + r <= SPEC["height"] + 0.05 * r).all()
    assert 0 < attrs["overlap_mean"] < 0.05


def test_same_seed_gives_the_same_file_contents(runs):
    _, _, (a, _, _), (b, _, _) = runs
    da, aa = _read(a)
    db, ab = _read(b)
    for k in ("x", "y", "r"):
        assert np.array_equal(da[k], db[k]), k
    for k in set(aa) - {"wall_time"}:
        assert np.array_equal(aa[k], ab[k]) if isinstance(aa[k], np.ndarray) else aa[k] == ab[k], k


BOND_SCRIPT = """
{% include "_cbm.py.j2" %}
import json
pk = load_packing(PATH)
ids = add_disks(pk["x"], pk["y"], pk["r"], 2650.0, 1e10, 3.5, 1.7)
O.engines = cbm_engines(0.7)
O.dt = 1e-9
n = bond_contacts(1e10, 3.5, 2e7, 5e7, 1.7, kn_lock=lock_kn(pk, 1e5))
dt = set_dt(0.7)
O.run(200, True)
res = dict(n_bonds=n, coordination=coordination(ids), packing=pk["coordination"], state=bond_state(),
           dt=dt, why=divergence_reason(0, pk["width"], 0, pk["height"]))
# three times the bound: the run must blow up, and divergence_reason must say so
O.dt = 3.0 * critical_dt(1.0)
for k in range(20):
    O.run(25, True)
    why = divergence_reason(0, pk["width"], 0, pk["height"])
    if why:
        break
res.update(unstable_why=why, unstable_steps=O.iter)
print("RESULT " + json.dumps(res))
"""


@pytest.fixture(scope="module")
def bonded(runs):
    profile, base, (path, _, _), _ = runs
    script = base / "bond.py"
    text = environment().from_string(BOND_SCRIPT).render(thickness=THICKNESS)
    script.write_text(f"PATH = {str(path)!r}\n" + text)
    proc = subprocess.run(profile.command(script), env=profile.env(), cwd=base, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.split("RESULT ", 1)[1])


def test_coordination_after_bonding_in_the_papers_range(bonded):
    res = bonded
    z = res["coordination"]
    assert 3.5 <= z["all"] <= 5.5, z
    assert z["all"] == pytest.approx(res["packing"])          # every genesis contact became a bond
    assert res["state"] == [res["n_bonds"], 0, 0]              # and none broke while the specimen rests
    assert res["why"] == ""


def test_time_step_bound_and_divergence_check(runs, bonded):
    # stable for 200 steps at set_dt(0.7) (checked above); at 3 x critical_dt(1.0) it diverges
    assert bonded["unstable_why"], "no divergence detected at 3x the critical time step"
    assert "left the specimen" in bonded["unstable_why"] or "NaN" in bonded["unstable_why"] \
        or "kinetic energy" in bonded["unstable_why"]


def test_a_genesis_that_cannot_settle_writes_a_failed_packing_with_its_reason(tmp_path):
    profile = yade_or_skip()
    spec = genesis.packing_spec(width=6e-3, height=6e-3, rmin=0.2e-3, ratio=1.67, seed=1,
                                max_steps=2500, unb_tol=1e-9)
    out = tmp_path / "packing.h5"
    script = tmp_path / "script.py"
    script.write_text(render("packing.py.j2", packing_context(spec, str(out))))
    proc = subprocess.run(profile.command(script), env=profile.env(), cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode != 0
    assert not (tmp_path / "packing.h5.tmp").exists()
    disks, attrs = _read(out)
    assert attrs["status"] == "failed" and "no equilibrium" in attrs["reason"]
    assert len(disks["r"]) == 0


def test_packing_file_carries_the_architecture_attributes(runs):
    from slt_cli.engine.spec import canonical_json
    _, _, (path, _, _), _ = runs
    _, attrs = _read(path)
    assert attrs["spec"] == canonical_json(SPEC)
    assert attrs["run_key"] == plan_packing(SPEC).key
    assert attrs["yade_version"]
    for k in ("width", "height", "porosity", "coordination", "n_disks", "seed", "status", "reason",
              "template_hash", "steps", "wall_time", "E_gen", "stress", "coordination_no_rattlers",
              "n_rattlers"):
        assert k in attrs, k
    assert attrs["width"] == SPEC["width"] and attrs["height"] == SPEC["height"]
    assert 0 < attrs["n_rattlers"] < attrs["n_disks"] / 4


def test_a_frictional_genesis_jams_looser_so_the_same_porosity_overlaps_more(runs, tmp_path):
    """Frictional disks jam at a lower solid fraction than frictionless ones, so grown to the same
    porosity they end more compressed: a larger mean overlap (measured at smoke: 1.35% -> 4.8% of R at
    genesis friction 0.25, docs/cbm-on-yade.md)."""
    profile, _, (plain_path, _, _), _ = runs
    rough_spec = genesis.packing_spec(width=8e-3, height=8e-3, rmin=0.2e-3, ratio=1.67, seed=7,
                                      genesis_friction=0.5)
    rough_path, _, _ = _genesis(tmp_path / "rough", profile, spec=rough_spec)
    plain, rough = _read(plain_path)[1], _read(rough_path)[1]
    assert rough["status"] == "ok" and abs(rough["porosity"] - plain["porosity"]) < 1e-9
    assert rough["overlap_mean"] > 2.0 * plain["overlap_mean"]
