# slt-spec: {"E_c":10000000000.0,"density":2650.0,"kind":"two_disk","kk":3.5,"mu":0.5,"r1":0.0002,"r2":0.0003,"sigma_cn":20000000.0,"tau_cs":50000000.0}
# slt-output: /abs/td.h5
# ---------------------------------------------------------------------------------------------
# two_disk.py.j2 -- two-disk checks of each CBM rule (slt). Context: spec_json (canonical JSON of
# {"kind": "two_disk", "r1", "r2", "E_c", "kk", "sigma_cn", "tau_cs", "mu", "density"}), output
# (absolute path of the HDF5 file), template_hash, thickness (m, for the CBM include). Disk 0 is
# held at the origin, disk 1 starts touching it at (r1 + r2, 0) and is moved kinematically
# (blockedDOFs 'xyzXYZ' + velocity), so each step adds a known displacement `du`. Each case
# writes a group /<case> with per-step series (normal displacement un, shear displacement us,
# normal force fn (compression > 0), shear force fs, bonded flag) and attributes;
# tests/test_cbm_two_disk.py asserts on them.
# Cases: normal (tension then compression, elastic), shear (elastic), tension_break,
#        shear_break_<F0> for several normal forces F0 (negative = tension), friction (after a
#        shear break under compression, then pulled apart), new_contact (a contact made after
#        bonding, with and without fix_new_contacts), gap_bond (a pair 0.4% of R1+R2 apart bonded
#        with gap=0.005). Each case's attributes also hold bond_state() after its last step.
# ---------------------------------------------------------------------------------------------
import json
import time

SPEC = json.loads("{\"E_c\":10000000000.0,\"density\":2650.0,\"kind\":\"two_disk\",\"kk\":3.5,\"mu\":0.5,\"r1\":0.0002,\"r2\":0.0003,\"sigma_cn\":20000000.0,\"tau_cs\":50000000.0}")
OUTPUT = "/abs/td.h5"
TEMPLATE_HASH = "\u003chash\u003e"

# <_cbm.py.j2 included here>
# ---- _h5.py.j2: the one atomic HDF5 write of every slt script (slt) ----
import os

import h5py


def write_h5(path, fill):
    """fill(f) writes path + '.tmp', which is then renamed to path: a reader never sees a half-written
    file, and a killed script leaves at most the .tmp, which nothing reads as a result."""
    tmp = path + ".tmp"
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with h5py.File(tmp, "w") as f:
        fill(f)
    os.replace(tmp, path)


def set_attrs(obj, values):
    """HDF5 attributes of a file, group or dataset from a dict."""
    for k, v in values.items():
        obj.attrs[k] = v

import yade.config

R1, R2 = float(SPEC["r1"]), float(SPEC["r2"])
E_C, KK = float(SPEC["E_c"]), float(SPEC["kk"])
SCN, TCS, MU = float(SPEC["sigma_cn"]), float(SPEC["tau_cs"]), float(SPEC["mu"])
RHO = float(SPEC["density"])
AREA = bond_area(R1, R2)
KN = E_C * AREA / (R1 + R2)
KS = KN / KK
DU = 1e-3 * SCN * AREA / KN   # displacement per step: 1e-3 of the tensile break displacement
T0 = time.time()


def scene(gap=0.0, bond=True, fix_every=0):
    cbm_reset()
    add_disks([0.0, R1 + R2 + gap], [0.0, 0.0], [R1, R2], RHO, E_C, KK, MU)
    O.engines = cbm_engines(damping=0.0, fix_every=fix_every)
    O.dt = 1e-8
    if bond:
        bond_contacts(E_C, KK, SCN, TCS, MU)
    for b in O.bodies:
        b.state.blockedDOFs = "xyzXYZ"
        b.state.vel = Vector3(0, 0, 0)
        b.state.angVel = Vector3(0, 0, 0)


def move(vx, vy, steps, rec, stop_when_broken=False):
    """Move disk 1 by (vx, vy)*DU per step, recording the contact after each step."""
    b = O.bodies[1]
    b.state.vel = Vector3(vx * DU / O.dt, vy * DU / O.dt, 0.0)
    for k in range(steps):
        p = Vector3(O.bodies[1].state.pos)  # the step computes its forces at the positions it starts from
        O.step()
        un = (R1 + R2) - p.norm()          # normal "overlap" of the centres (> 0 in compression)
        # YADE's shear increment is the relative velocity times dt of the current step, so the
        # shear force already includes this step's motion: tangential displacement after the step
        us = O.bodies[1].state.pos[1]
        if O.interactions.has(0, 1) and O.interactions[0, 1].isReal:
            i = O.interactions[0, 1]
            fn = i.phys.normalForce.dot(i.geom.normal)
            fs = i.phys.shearForce.norm()
            bonded = 0.0 if (not isinstance(i.phys, CohFrictPhys) or i.phys.cohesionBroken) else 1.0
            kn = i.phys.kn
            ks = i.phys.ks
            alive = 1.0
        else:
            fn = fs = bonded = kn = ks = alive = 0.0
        rec.append((un, us, fn, fs, bonded, kn, ks, alive))
        STATE[:] = bond_state()
        if stop_when_broken and bonded == 0.0:
            break
    b.state.vel = Vector3(0, 0, 0)


RESULTS = {}
STATE = [0, 0, 0]  # bond_state() after the last step: (intact, broken_normal, broken_shear)


def case(name, rows, **attrs):
    attrs.update(intact=STATE[0], broken_normal=STATE[1], broken_shear=STATE[2])
    RESULTS[name] = (np.array(rows, dtype=float).reshape(-1, 8), attrs)


def run_cases():
    # normal stiffness: tension to half the strength, then back to as much compression
    scene()
    rec = []
    move(1.0, 0.0, 500, rec)
    move(-1.0, 0.0, 1000, rec)
    case("normal", rec)
    # shear stiffness: tangential motion to 20% of the shear strength
    scene()
    rec = []
    steps = int(0.2 * TCS * AREA / KS / DU)
    move(0.0, 1.0, steps, rec)
    case("shear", rec)
    # tensile break at sigma_cn*A
    scene()
    rec = []
    move(1.0, 0.0, 2000, rec, stop_when_broken=True)
    case("tension_break", rec)
    # shear break at tau_cs*A whatever the normal force (F0 < 0: tension below sigma_cn*A)
    for label, f0 in (("m05", -0.5 * SCN * AREA), ("0", 0.0), ("p1", 1.0 * TCS * AREA),
                      ("p3", 3.0 * TCS * AREA)):
        scene()
        rec = []
        n_pre = int(round(abs(f0) / KN / DU))
        if n_pre:
            move(-1.0 if f0 > 0 else 1.0, 0.0, n_pre, rec)
        n_pre = len(rec)
        shear_steps = int(1.5 * TCS * AREA / KS / DU)
        move(0.0, 1.0, shear_steps, rec, stop_when_broken=True)
        case("shear_break_" + label, rec, f0=f0, n_pre=n_pre)
    # friction after a shear break under compression F0 = tau_cs*A: keep shearing, then pull apart
    scene()
    rec = []
    f0 = TCS * AREA
    n_pre = int(round(f0 / KN / DU))
    move(-1.0, 0.0, n_pre, rec)
    move(0.0, 1.0, int(1.5 * TCS * AREA / KS / DU), rec, stop_when_broken=True)
    n_break = len(rec)
    move(0.0, 1.0, 2000, rec)
    n_slide = len(rec)
    move(1.0, 0.0, 2 * n_pre, rec)
    case("friction", rec, n_break=n_break, n_slide=n_slide, f0=f0)
    # near-touching pair bonded through a gap tolerance: stress-free where made, breaks at
    # sigma_cn*A counted from there
    gap = 0.004 * (R1 + R2)
    scene(gap=gap, bond=False)
    n_gap = bond_contacts(E_C, KK, SCN, TCS, MU, gap=0.005)
    for b in O.bodies:
        b.state.blockedDOFs = "xyzXYZ"
    rec = []
    move(1.0, 0.0, 2000, rec, stop_when_broken=True)
    case("gap_bond", rec, gap=gap, n_bonds=n_gap)
    # contact made after bonding (not bonded): stiffness with and without fix_new_contacts
    for label, every in (("fixed", 1), ("raw", 0)):
        scene(gap=50 * DU, bond=True, fix_every=every)
        rec = []
        move(-1.0, 0.0, 100, rec)
        case("new_contact_" + label, rec, fix_every=every)
    # a contact made in the very first step after bonding is fixed too (iteration bookkeeping)
    scene(gap=50 * DU, bond=True)
    O.bodies[1].state.pos = Vector3(R1 + R2 - DU, 0.0, 0.0)
    rec = []
    move(0.0, 0.0, 1, rec)
    n_fixed = fix_new_contacts()
    move(0.0, 0.0, 1, rec)
    case("new_contact_first_step", rec, n_fixed=n_fixed)
    # critical time step of two touching bonded disks versus the exact bound
    scene()
    m1, m2 = O.bodies[0].state.mass, O.bodies[1].state.mass
    for b in O.bodies:
        b.state.blockedDOFs = "zXY"
    RESULTS["dt"] = (np.zeros((0, 8)), dict(critical_dt=critical_dt(1.0),
                                             exact_normal=2.0 * math.sqrt(m1 * m2 / (m1 + m2) / KN)))


def save(status, reason):
    def fill(f):
        for name, (rows, attrs) in RESULTS.items():
            g = f.create_group(name)
            for k, col in enumerate(("un", "us", "fn", "fs", "bonded", "kn", "ks", "alive")):
                g.create_dataset(col, data=rows[:, k] if len(rows) else np.zeros(0))
            set_attrs(g, attrs)
        set_attrs(f, dict(status=status, reason=reason, kind="two_disk",
                          spec=json.dumps(SPEC, sort_keys=True), yade_version=str(yade.config.version),
                          template_hash=TEMPLATE_HASH, kn=KN, ks=KS, area=AREA, du=DU,
                          wall_time=time.time() - T0))

    write_h5(OUTPUT, fill)


try:
    run_cases()
    save("ok", "")
except Exception as err:
    save("failed", "%s: %s" % (type(err).__name__, err))
    raise
