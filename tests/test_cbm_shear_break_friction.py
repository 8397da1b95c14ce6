"""A shear break under high friction must not raise the shear force (real YADE, ~2 s).

YADE 2023.02a's Law2_ScGeom6D_CohFrictPhys_CohesionMoment, breaking a bond in shear, rescales the shear
force to the friction limit, Fs <- Fs * mu*Fn/Fs, also when mu*Fn > Fs: the force jumps up to mu*Fn.
PFC's contact bond keeps min(Fs, mu*Fn). That jump (x12 on one contact) set off the mu = 10 UCS blow-up
(docs/cbm-on-yade.md, "Shear break under high friction"). The CBM include's guard (_bonded_friction)
keeps the force at the bond's shear strength; the 'raw' case removes the guard and shows the jump.
"""

from __future__ import annotations

import json
import subprocess

import pytest

from slt_cli.engine.templates import render
from slt_cli.equations import THICKNESS
from yade_helpers import yade_or_skip

pytestmark = pytest.mark.yade

CBM = render("_cbm.py.j2", {"thickness": THICKNESS})
R1, R2, E_C, KK, SCN, TCS, MU = 2e-4, 3e-4, 1e10, 3.5, 2e7, 5e7, 10.0
AREA = 2 * R1
F0 = 3 * TCS * AREA                       # compression: mu*F0 = 30 x the shear strength

SCRIPT = """
import json, sys
R1, R2, E_C, KK, SCN, TCS, MU = %r
AREA = bond_area(R1, R2)
KN = E_C * AREA / (R1 + R2)
DU = 1e-3 * TCS * AREA / KN
out = {}
for case in ("guarded", "raw"):
    cbm_reset()
    add_disks([0.0, R1 + R2], [0.0, 0.0], [R1, R2], 2650.0, E_C, KK, MU)
    O.engines = cbm_engines(damping=0.0)
    O.dt = 1e-8
    bond_contacts(E_C, KK, SCN, TCS, MU)
    for b in O.bodies:
        b.state.blockedDOFs = "xyzXYZ"
        b.state.vel = Vector3(0, 0, 0)
        b.state.angVel = Vector3(0, 0, 0)
    b = O.bodies[1]
    b.state.vel = Vector3(-DU / O.dt, 0, 0)
    for k in range(int(round(%r / KN / DU))):
        O.step()
    bond_state()                               # a scene's sample: refreshes the guard
    i = O.interactions[0, 1]
    if case == "raw":
        i.phys.tangensOfFrictionAngle = MU     # what YADE would use without the guard
    b.state.vel = Vector3(0, DU / O.dt, 0)
    fs_before = fn = 0.0
    for k in range(100000):
        O.step()
        if i.phys.cohesionBroken:
            break
        fs_before = i.phys.shearForce.norm()
        fn = i.phys.normalForce.norm()
    fs_after = i.phys.shearForce.norm()
    bond_state()                               # next sample: the broken contact gets mu
    out[case] = dict(fs_before=fs_before, fs_after=fs_after, fn=fn, tan_after=i.phys.tangensOfFrictionAngle)
print("RESULT " + json.dumps(out))
""" % ((R1, R2, E_C, KK, SCN, TCS, MU), F0)


@pytest.fixture(scope="module")
def res(tmp_path_factory):
    profile = yade_or_skip()
    script = tmp_path_factory.mktemp("shear_break") / "script.py"
    script.write_text(CBM + SCRIPT)
    proc = subprocess.run(profile.command(script), env=profile.env(), cwd=script.parent, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = next(x for x in proc.stdout.splitlines() if x.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


def test_yade_raises_the_shear_force_to_mu_fn_at_a_shear_break(res):
    r = res["raw"]
    assert r["fs_before"] == pytest.approx(TCS * AREA, rel=2e-3)
    assert r["fs_after"] == pytest.approx(MU * r["fn"], rel=1e-3)   # the jump the guard prevents
    assert r["fs_after"] > 20 * r["fs_before"]


def test_guarded_shear_break_keeps_the_force_at_the_strength_then_friction_is_mu(res):
    r = res["guarded"]
    # shearing the fixed pair opens it a little: Fn fell 1% since the sample (measured 59 397 N)
    assert r["fn"] == pytest.approx(F0, rel=2e-2)
    assert r["fs_before"] == pytest.approx(TCS * AREA, rel=2e-3)
    # PFC: min(Fs, mu*Fn) = Fs; the guard gives Fs * Fn(now)/Fn(sample): 19 806 N for 20 000 N
    assert TCS * AREA * (1 - 2e-2) <= r["fs_after"] <= TCS * AREA * (1 + 2e-3)
    assert r["tan_after"] == pytest.approx(MU, rel=1e-12)
