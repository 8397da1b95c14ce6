"""Moment-carrying bonds on two disks, on real YADE (two processes, ~3 s).

The CBM include rendered with the moment lever (rolling_stiffness alpha, rolling_friction eta):
- an intact bond under an imposed relative rotation theta carries M = -kr theta, kr = alpha ks R1 R2 with
  the CBM's ks, however far beyond eta min(R1,R2) |Fn| (no bond moment strength in YADE 2023.02a);
- once a bond broke in shear (seen at the next sample) and on a contact made after bonding, the rolling
  moment stops at eta min(R1,R2) |Fn|;
- the time step bounds the spin's own frequency, (kr + ks R2^2)/I2, which the rolling spring raises
  (at alpha 20 the bound without it would be too long).
"""

from __future__ import annotations

import json
import math
import subprocess

import pytest

from slt_cli.engine.templates import render
from slt_cli.equations import THICKNESS
from yade_helpers import yade_or_skip

pytestmark = pytest.mark.yade

R1, R2, E_C, KK, SCN, TCS, MU, RHO = 2e-4, 3e-4, 1e10, 3.5, 2e7, 5e7, 1.7, 2650.0
ALPHA, ETA = 1.0, 0.5
AREA = 2 * min(R1, R2) * THICKNESS
KN = E_C * AREA / (R1 + R2)
KS = KN / KK
KR = ALPHA * KS * R1 * R2
F0 = 0.5 * SCN * AREA          # compression of the pair in the break and new-contact cases

LAW = """
import json
R1, R2, E_C, KK, SCN, TCS, MU, RHO, F0 = %r
AREA = bond_area(R1, R2)
KN = E_C * AREA / (R1 + R2)
DT = 1e-8
out = {}


def scene(gap=0.0):
    cbm_reset()
    add_disks([0.0, R1 + R2 + gap], [0.0, 0.0], [R1, R2], RHO, E_C, KK, MU)
    O.engines = cbm_engines(damping=0.0)
    O.dt = DT
    n = bond_contacts(E_C, KK, SCN, TCS, MU)
    for b in O.bodies:
        b.state.blockedDOFs = "xyzXYZ"
        b.state.vel = Vector3(0, 0, 0)
        b.state.angVel = Vector3(0, 0, 0)
    return n


def move(vx, vy, spin, steps):
    b = O.bodies[1].state
    b.vel, b.angVel = Vector3(vx / DT, vy / DT, 0), Vector3(0, 0, spin / DT)
    for k in range(steps):
        O.step()
    b.vel, b.angVel = Vector3(0, 0, 0), Vector3(0, 0, 0)


def contact():
    i = O.interactions[0, 1]
    return dict(M=i.phys.moment_bending[2], fn=i.phys.normalForce.norm(), kr=i.phys.kr, ks=i.phys.ks,
                max_roll=i.phys.maxRollPl, broken=bool(i.phys.cohesionBroken))


# intact bond, no normal force: rotate disk 1 by 2000 x 1e-5 rad
scene()
move(0, 0, 1e-5, 2000)
c = contact()
c.update(theta=2000 * 1e-5, e_el=elastic_energy(),
         e_fs=CBM["law2coh"].normElastEnergy() + CBM["law2coh"].shearElastEnergy())
out["intact"] = c

# compress to F0, shear until the bond breaks, then the sample; rotate before and after it
scene()
move(-F0 / KN / 100, 0, 0, 100)
for k in range(100000):
    move(0, 1e-3 * TCS * AREA / (KN / KK), 0, 1)
    if O.interactions[0, 1].phys.cohesionBroken:
        break
out["break_before_sample"] = contact()
bond_state()
move(0, 0, 1e-5, 2000)
out["break_rolled"] = contact()

# a contact made after bonding (no bond): closed to F0, fixed at the sample, rotated
n = scene(gap=1e-6)
move(-(1e-6 + F0 / KN) / 100, 0, 0, 100)
fix_new_contacts()
c = contact()
move(0, 0, 1e-5, 2000)
c.update(bonds=n, rolled=contact())
out["new_contact"] = c
print("RESULT " + json.dumps(out))
""" % ((R1, R2, E_C, KK, SCN, TCS, MU, RHO, F0),)

SPIN = """
import json
R1, R2, E_C, KK, SCN, TCS, MU, RHO = %r


def pair():
    cbm_reset()
    add_disks([0.0, R1 + R2], [0.0, 0.0], [R1, R2], RHO, E_C, KK, MU)
    O.engines = cbm_engines(damping=0.0)
    O.dt = 1e-8
    bond_contacts(E_C, KK, SCN, TCS, MU)


pair()
dt = critical_dt(1.0)
ALPHA_KR, kept = 0.0, ALPHA_KR
dt_without_kr = critical_dt(1.0)   # what the bound would be without the rolling spring
ALPHA_KR = kept
i = O.interactions[0, 1]
out = dict(dt=dt, dt_without_kr=dt_without_kr, kr=i.phys.kr, ks=i.phys.ks, inertia=O.bodies[1].state.inertia[2])
for name, step in (("bound", 0.95 * dt), ("without_kr", 0.95 * dt_without_kr)):
    # disk 0 held, disk 1 only spins: an oscillator of exactly omega^2 = (kr + ks R2^2) / I2
    pair()
    O.bodies[0].state.blockedDOFs = "xyzXYZ"
    s = O.bodies[1].state
    s.blockedDOFs = "xyzXY"
    s.vel, s.angVel = Vector3(0, 0, 0), Vector3(0, 0, 1.0)
    O.dt = step
    spins = []
    for k in range(3000):
        O.step()
        spins.append(abs(s.angVel[2]))
    out[name] = [max(spins[:1000]), max(spins[-1000:])]
print("RESULT " + json.dumps(out))
""" % ((R1, R2, E_C, KK, SCN, TCS, MU, RHO),)


def _run(tmp_path_factory, name, lever, body):
    profile = yade_or_skip()
    cbm = render("_cbm.py.j2", {"thickness": THICKNESS, **lever})
    script = tmp_path_factory.mktemp(name) / "script.py"
    script.write_text(cbm + body)
    proc = subprocess.run(profile.command(script), env=profile.env(), cwd=script.parent, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    line = next(x for x in proc.stdout.splitlines() if x.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


@pytest.fixture(scope="module")
def law(tmp_path_factory):
    return _run(tmp_path_factory, "moment_law", {"rolling_stiffness": ALPHA, "rolling_friction": ETA}, LAW)


def test_intact_bond_carries_kr_theta_without_limit(law):
    c = law["intact"]
    assert c["kr"] == pytest.approx(KR, rel=1e-12) and c["ks"] == pytest.approx(KS, rel=1e-12)
    assert c["M"] == pytest.approx(-KR * c["theta"], rel=1e-9)       # restoring, M = -kr theta
    assert c["fn"] < 1e-6 * F0 and c["max_roll"] == -1.0 and not c["broken"]  # beyond eta R |Fn| = 0
    # the rolling spring's energy is in the elastic energy (the divergence and fragment checks read it)
    assert c["e_el"] - c["e_fs"] == pytest.approx(c["M"] ** 2 / (2 * KR), rel=1e-9)


def test_after_a_shear_break_the_rolling_moment_stops_at_eta_min_r_fn(law):
    before, after = law["break_before_sample"], law["break_rolled"]
    assert before["broken"] and before["max_roll"] == -1.0   # until the next sample: still elastic
    assert after["fn"] > 0.8 * F0   # shearing the held pair opened it a little (us^2 / 2L: -15%)
    assert after["max_roll"] == pytest.approx(ETA * min(R1, R2), rel=1e-12)
    assert abs(after["M"]) == pytest.approx(ETA * min(R1, R2) * after["fn"], rel=1e-9)
    assert KR * 2000 * 1e-5 > 5 * abs(after["M"])                   # the limit, not the spring, holds it


def test_a_new_contact_gets_the_cbm_kr_and_the_rolling_limit(law):
    c = law["new_contact"]
    assert c["bonds"] == 0 and c["broken"]
    assert c["kr"] == pytest.approx(KR, rel=1e-12)                   # fixed from YADE's ks to the CBM's
    assert c["max_roll"] == pytest.approx(ETA * min(R1, R2), rel=1e-12)
    r = c["rolled"]
    assert r["fn"] > F0            # closed under YADE's stiffer kn, its force kept when fixed (+24%)
    assert abs(r["M"]) == pytest.approx(ETA * min(R1, R2) * r["fn"], rel=1e-9)


def test_time_step_bounds_the_rolling_spin(tmp_path_factory):
    alpha = 20.0
    r = _run(tmp_path_factory, "moment_dt", {"rolling_stiffness": alpha, "rolling_friction": 0.0}, SPIN)
    assert r["kr"] == pytest.approx(alpha * KS * R1 * R2, rel=1e-12)
    exact = 2.0 / math.sqrt((r["kr"] + r["ks"] * R2 ** 2) / r["inertia"])   # the held pair's spin mode
    assert r["dt"] <= exact and r["dt_without_kr"] > exact                   # the kr term is needed here
    # stepping at 0.95 of the bound the undamped spin keeps its amplitude; at 0.95 of the bound without
    # the rolling spring it grows without limit
    first, last = r["bound"]
    assert first < 1.2 and last == pytest.approx(first, rel=1e-3)
    assert not r["without_kr"][1] < 1e3   # grew by 1e3 or more, or overflowed (inf, NaN)
