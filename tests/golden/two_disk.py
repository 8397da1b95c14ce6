# slt-spec: {"E_c":10000000000.0,"density":2650.0,"kind":"two_disk","kk":3.5,"mu":0.5,"r1":0.0002,"r2":0.0003,"sigma_cn":20000000.0,"tau_cs":50000000.0}
# slt-output: /abs/td.h5
# ---------------------------------------------------------------------------------------------
# two_disk.py.j2 -- two-disk checks of each CBM rule (slt). Context: spec_json (canonical JSON of
# {"kind": "two_disk", "r1", "r2", "E_c", "kk", "sigma_cn", "tau_cs", "mu", "density"}), output
# (absolute path of the HDF5 file), template_hash. Disk 0 is held at the origin, disk 1 starts
# touching it at (r1 + r2, 0) and is moved kinematically (blockedDOFs 'xyzXYZ' + velocity), so each
# step adds a known displacement `du`. Each case writes a group /<case> with per-step series
# (normal displacement un, shear displacement us, normal force fn (compression > 0), shear force
# fs, bonded flag) and attributes; tests/test_cbm_two_disk.py asserts on them.
# Cases: normal (tension then compression, elastic), shear (elastic), tension_break,
#        shear_break_<F0> for several normal forces F0 (negative = tension), friction (after a
#        shear break under compression, then pulled apart), new_contact (a contact made after
#        bonding, with and without fix_new_contacts), gap_bond (a pair 0.4% of R1+R2 apart bonded
#        with gap=0.005). Each case's attributes also hold bond_state() after its last step.
# ---------------------------------------------------------------------------------------------
import json
import os
import time

SPEC = json.loads("{\"E_c\":10000000000.0,\"density\":2650.0,\"kind\":\"two_disk\",\"kk\":3.5,\"mu\":0.5,\"r1\":0.0002,\"r2\":0.0003,\"sigma_cn\":20000000.0,\"tau_cs\":50000000.0}")
OUTPUT = "/abs/td.h5"
TEMPLATE_HASH = "\u003chash\u003e"

# ---------------------------------------------------------------------------------------------
# _cbm.py.j2 -- the contact bond model (CBM) of PFC2D emulated on YADE 2023.02a (slt).
# Included verbatim into every test script ({% include "_cbm.py.j2" %}); it has no
# template variables, so it can also be exec'd as plain Python (tests do that).
#
# API (SI units, disks of thickness T = 1 m held in the x-y plane):
#   cbm_reset() -> empty scene (O.reset()) and CBM bookkeeping
#   add_disks(x, y, r, density, E_c=1e10, kk=3.5, mu=0.0) -> list of body ids
#       spheres with blockedDOFs 'zXY', mass rho*pi*R^2*T, inertia 1/2 m R^2, one CohFrictMat per
#       disk with young = E_c*T/R (so YADE's kn of a new contact is E_c*T; fix_new_contacts makes it exact)
#   add_wall(position, axis, sense=0, mu_wall=0.0, E_c=1e10, kk=3.5) -> body id (utils.wall, FrictMat)
#   load_packing(path) -> dict(x, y, r, width, height, porosity, coordination, n_disks, seed,
#       E_gen, stress, key); raises if the packing failed
#   cbm_engines(damping=0.7, fix_every=0) -> engine list for O.engines (labels kept in CBM[...])
#   lock_kn(packing, sigma0=1e5) -> kn_lock for bond_contacts: locked-in forces at stress sigma0
#   specimen_bounds() -> (xmin, xmax, ymin, ymax) of the disks' edges (put platens there)
#   bond_contacts(E_c, kk, sigma_cn, tau_cs, mu, gap=0.0, kn_lock=None) -> number of bonds
#       bonds touching contacts and those with a gap <= gap*(R1+R2); per bond kn = E_c*A/L,
#       ks = kn/kk, A = 2*min(R1,R2)*T, L = R1+R2, normal strength sigma_cn*A, shear strength
#       tau_cs*A (friction off while bonded), mu after breaking; normal force kept continuous.
#   fix_new_contacts() -> number fixed: CBM kn, ks, mu on contacts made after bonding (also walls:
#       kn = 2*E_c*T, ks = kn/kk); cbm_engines(fix_every=K) runs it every K steps.
#   critical_dt(safety=0.7) -> dt from the real per-contact kn, ks, disk masses and inertias
#       (Gershgorin bound of the mass-scaled stiffness matrix); set_dt(safety) sets O.dt to it.
#   bond_state() -> (n_intact, n_broken_normal, n_broken_shear); call it at every sample (it also
#       refreshes the shear-break friction guard, see _bonded_friction).
#   coordination(ids=None) -> dict(all=2*Nc/N, no_rattlers=..., n_rattlers=..., n_contacts=...)
#   divergence_reason(xmin, xmax, ymin, ymax, ke_limit=None, margin=0.5, ke_ratio=100) -> "" or a
#       one-line reason (NaN, disk out of the box grown by margin, kinetic energy > ke_limit or
#       > ke_ratio * the largest elastic energy stored so far); elastic_energy() -> J
#   wall_stress(wall_id, axis, length) -> compressive stress on a wall (N / (length*T))
# ---------------------------------------------------------------------------------------------
import math

import numpy as np
from yade import O, utils
from yade.wrapper import (CohFrictMat, CohFrictPhys, FrictMat, ForceResetter, InsertionSortCollider,
                          InteractionLoop, NewtonIntegrator, PyRunner, Bo1_Sphere_Aabb, Bo1_Wall_Aabb,
                          Ig2_Sphere_Sphere_ScGeom6D, Ig2_Wall_Sphere_ScGeom,
                          Ip2_CohFrictMat_CohFrictMat_CohFrictPhys, Ip2_FrictMat_FrictMat_FrictPhys,
                          Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
                          Law2_ScGeom_FrictPhys_CundallStrack)
from yade.minieigenHP import Vector3

T = 1.0                 # disk thickness (m): eq. 3's t = 1 of a 2D model
WALL_E_FACTOR = 1e8     # wall young = this * E_c: the harmonic mean then gives a disk-wall kn ~ 2*E_c*T
HUGE = 1e30             # material cohesion while bonding: no bond may break in the bonding step

CBM = {"params": None, "bonds": {}, "last_fix_iter": -1, "disks": set(), "walls": set(),
       "broken_normal": 0, "broken_shear": 0, "e_el_max": 0.0}


def cbm_reset():
    """Empty scene and CBM state (several scenes in one script, e.g. the two-disk checks)."""
    O.reset()
    CBM.update(params=None, bonds={}, last_fix_iter=-1, disks=set(), walls=set(),
               broken_normal=0, broken_shear=0, e_el_max=0.0)


def _disk_material(R, density, E_c, kk, mu):
    # One material per disk: YADE's Ip2 gives kn = 2 E1R1 E2R2/(E1R1 + E2R2); with E_i = E_c*T/R_i
    # every new disk-disk contact starts at kn = E_c*T, the CBM value for equal radii.
    return CohFrictMat(young=E_c * T / R, poisson=1.0 / kk, frictionAngle=math.atan(mu),
                       density=density, isCohesive=True, fragile=True, momentRotationLaw=False,
                       alphaKr=0.0, alphaKtw=0.0, normalCohesion=HUGE, shearCohesion=HUGE)


def add_disks(x, y, r, density, E_c=1e10, kk=3.5, mu=0.0):
    """Disks as spheres held in the plane (z, X and Y rotations blocked), 2D mass and inertia."""
    bodies = []
    for xi, yi, ri in zip(x, y, r):
        ri = float(ri)
        b = utils.sphere((float(xi), float(yi), 0.0), ri,
                         material=_disk_material(ri, density, E_c, kk, mu))
        m = density * math.pi * ri * ri * T
        b.state.mass = m
        inertia = 0.5 * m * ri * ri
        b.state.inertia = Vector3(inertia, inertia, inertia)
        b.state.blockedDOFs = "zXY"
        bodies.append(b)
    ids = O.bodies.append(bodies)
    CBM["disks"].update(ids)
    return ids


def add_wall(position, axis, sense=0, mu_wall=0.0, E_c=1e10, kk=3.5):
    """A rigid infinite wall (FrictMat: a CohFrictMat wall aborted YADE while bonding)."""
    mat = FrictMat(young=WALL_E_FACTOR * E_c, poisson=1.0 / kk, frictionAngle=math.atan(mu_wall),
                   density=0.0)
    w = utils.wall(position, axis, sense=sense, material=mat)
    wid = O.bodies.append(w)
    CBM["walls"].add(wid)
    return wid


def load_packing(path):
    import h5py
    with h5py.File(path, "r") as f:
        if f.attrs.get("status", "ok") != "ok":
            raise RuntimeError("packing %s failed: %s" % (path, f.attrs.get("reason", "")))
        out = {k: np.array(f["disks/" + k][...], dtype=float) for k in ("x", "y", "r")}
        for k in ("width", "height", "porosity", "coordination", "n_disks", "seed", "E_gen", "stress"):
            v = f.attrs[k]
            out[k] = v.item() if hasattr(v, "item") else v
        out["key"] = str(f.attrs.get("run_key", ""))
    return out


def lock_kn(packing, sigma0=1e5):
    """Stiffness that turns a genesis overlap into a locked-in force at isotropic stress sigma0."""
    return packing["E_gen"] * T * sigma0 / packing["stress"]


def specimen_bounds(ids=None):
    """(xmin, xmax, ymin, ymax) of the disks' outer edges: where platens touch without overlap."""
    ids = CBM["disks"] if ids is None else ids
    xs = [(O.bodies[i].state.pos[0], O.bodies[i].state.pos[1], O.bodies[i].shape.radius) for i in ids]
    return (min(x - r for x, y, r in xs), max(x + r for x, y, r in xs),
            min(y - r for x, y, r in xs), max(y + r for x, y, r in xs))


def cbm_engines(damping=0.7, fix_every=0):
    """Only what a CBM scene needs: no gravity, no moment law, no recorder."""
    CBM["bo1s"] = Bo1_Sphere_Aabb()
    CBM["ig2ss"] = Ig2_Sphere_Sphere_ScGeom6D()
    CBM["ip2coh"] = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=False,
                                                             setCohesionOnNewContacts=False)
    CBM["law2coh"] = Law2_ScGeom6D_CohFrictPhys_CohesionMoment()
    CBM["newton"] = NewtonIntegrator(damping=damping, gravity=(0, 0, 0))
    engines = [
        ForceResetter(),
        InsertionSortCollider([CBM["bo1s"], Bo1_Wall_Aabb()]),
        InteractionLoop(
            [CBM["ig2ss"], Ig2_Wall_Sphere_ScGeom()],
            [CBM["ip2coh"], Ip2_FrictMat_FrictMat_FrictPhys()],
            [CBM["law2coh"], Law2_ScGeom_FrictPhys_CundallStrack()],
        ),
        CBM["newton"],
    ]
    if fix_every:
        engines.append(PyRunner(command="fix_new_contacts()", iterPeriod=int(fix_every)))
    return engines


def _cbm_kn(r1, r2, E_c):
    # eq. 5: kn = E_c*A/L with A = 2*min(R1,R2)*T (eq. 3) and L = R1 + R2
    return E_c * 2.0 * min(r1, r2) * T / (r1 + r2)


def _set_stiffness(i, kn, ks):
    # Changing kn on an overlapping contact would make the force jump: keep Fn = kn*(pd - unp)
    # continuous by moving unp.
    ph = i.phys
    pd = i.geom.penetrationDepth
    if isinstance(ph, CohFrictPhys):
        fn = ph.kn * (pd - ph.unp)
        ph.kn = kn
        ph.unp = pd - fn / kn
    else:
        ph.kn = kn  # FrictPhys walls: force = kn * pd, no plastic offset; only ever set once
    ph.ks = ks


def bond_contacts(E_c, kk, sigma_cn, tau_cs, mu, gap=0.0, kn_lock=None):
    """Install contact bonds on every touching pair and on near pairs with gap <= gap*(R1+R2).

    Call it on a freshly built scene, before any other step: the collider only looks for the near
    pairs (enlarged bounds) on its first pass.

    A touching pair keeps its normal force: kn_lock*overlap if kn_lock is given (a packing loaded
    from packing.h5: lock_kn(packing, sigma0)), else the force YADE computed in the bonding step.
    """
    CBM["params"] = dict(E_c=float(E_c), kk=float(kk), sigma_cn=float(sigma_cn),
                         tau_cs=float(tau_cs), mu=float(mu), gap=float(gap))
    for bid in CBM["disks"]:
        mat = O.bodies[bid].material
        mat.young = E_c * T / O.bodies[bid].shape.radius
        mat.poisson = 1.0 / kk
        mat.frictionAngle = math.atan(mu)
        mat.normalCohesion = HUGE
        mat.shearCohesion = HUGE
    dt = O.dt
    if gap > 0:
        CBM["ig2ss"].interactionDetectionFactor = 1.0 + gap
        CBM["bo1s"].aabbEnlargeFactor = 1.0 + gap
    CBM["ip2coh"].setCohesionNow = True
    # One step to create the interactions and bonds; a vanishing step so that gap bonds (in tension
    # until unp is set below) do not pull their disks.
    O.dt = dt * 1e-9
    O.step()
    O.dt = dt
    CBM["ip2coh"].setCohesionNow = False
    CBM["ig2ss"].interactionDetectionFactor = 1.0
    CBM["bo1s"].aabbEnlargeFactor = -1.0
    for b in O.bodies:
        if b.id in CBM["disks"]:
            b.state.vel = Vector3(0, 0, 0)
            b.state.angVel = Vector3(0, 0, 0)
    bonds = {}
    tan_mu = float(mu)
    for i in O.interactions:
        if not i.isReal or not isinstance(i.phys, CohFrictPhys):
            continue
        r1, r2 = O.bodies[i.id1].shape.radius, O.bodies[i.id2].shape.radius
        area = 2.0 * min(r1, r2) * T
        kn = _cbm_kn(r1, r2, E_c)
        ph = i.phys
        pd = i.geom.penetrationDepth
        if pd < 0:
            ph.kn = kn
            ph.unp = pd  # a gap bond is stress-free where it is made
        elif kn_lock is not None:
            ph.kn = kn
            ph.unp = pd - kn_lock * pd / kn  # Fn = kn*(pd - unp) = kn_lock*pd
        else:
            _set_stiffness(i, kn, kn / kk)
        ph.ks = kn / kk
        ph.normalAdhesion = sigma_cn * area
        ph.shearAdhesion = tau_cs * area
        ph.cohesionDisablesFriction = True  # PFC contact bond: shear strength independent of Fn
        ph.tangensOfFrictionAngle = _bonded_friction(tan_mu, ph.shearAdhesion,
                                                     ph.kn * (pd - ph.unp))
        ph.fragile = True
        ph.cohesionBroken = False
        ph.shearForce = Vector3(0, 0, 0)
        bonds[(i.id1, i.id2)] = [0.0, 0.0]  # last seen utilisation (normal, shear), for bond_state
    for i in O.interactions:
        if i.isReal and not isinstance(i.phys, CohFrictPhys):
            _fix_wall(i)
    CBM["bonds"] = bonds
    CBM["broken_normal"] = CBM["broken_shear"] = 0
    CBM["last_fix_iter"] = O.iter - 1  # the bonding step's contacts are done (see fix_new_contacts)
    return len(bonds)


def _bonded_friction(mu, shear_strength, fn):
    """Friction coefficient an intact bond carries (unused while bonded, used at its shear break).

    Why: when YADE 2023.02a's Law2_ScGeom6D_CohFrictPhys_CohesionMoment breaks a bond in shear it
    rescales the shear force to the friction limit, Fs <- Fs * (mu*Fn/Fs), also when mu*Fn > Fs: the
    force jumps UP to mu*Fn (measured at mu = 10: 2.04e4 N -> 2.49e5 N in one step, +16 J of spring
    energy from one contact; a cascade of these blew the smoke UCS up).  PFC keeps min(Fs, mu*Fn).
    With the bond's coefficient at most tau_cs*A/Fn (Fn of the last sample) the rescaled force is at
    most the bond's shear strength (Fs at the break, to within one increment and the change of Fn
    since the sample); bond_state() refreshes it at every sample and gives broken bonds mu.
    """
    if fn > 0 and mu * fn > shear_strength:
        return shear_strength / fn
    return mu


def _fix_wall(i):
    p = CBM["params"]
    kn = 2.0 * p["E_c"] * T  # PFC5 deformability method: ball-facet A = 2RT, L = R
    i.phys.kn = kn
    i.phys.ks = kn / p["kk"]


def fix_new_contacts():
    """Give contacts made since the last call the CBM stiffness (YADE's Ip2 uses its own formula)."""
    p = CBM["params"]
    if p is None:
        return 0
    since = CBM["last_fix_iter"]
    n = 0
    for i in O.interactions:
        if i.iterMadeReal <= since or not i.isReal:
            continue
        if isinstance(i.phys, CohFrictPhys):
            r1, r2 = O.bodies[i.id1].shape.radius, O.bodies[i.id2].shape.radius
            kn = _cbm_kn(r1, r2, p["E_c"])
            _set_stiffness(i, kn, kn / p["kk"])
        else:
            _fix_wall(i)
        n += 1
    # Contacts of iterations < O.iter are done. Those of iteration O.iter (when a PyRunner calls this
    # inside a step) are seen again next time, which is harmless: the same kn keeps unp as it is.
    CBM["last_fix_iter"] = O.iter - 1
    return n


def _contact_arrays():
    rows = []
    for i in O.interactions:
        if not i.isReal:
            continue
        b1, b2 = O.bodies[i.id1], O.bodies[i.id2]
        n = i.geom.normal
        r1 = b1.shape.radius if b1.id in CBM["disks"] else 0.0
        r2 = b2.shape.radius if b2.id in CBM["disks"] else 0.0
        rows.append((i.id1, i.id2, i.phys.kn, i.phys.ks, n[0], n[1], r1, r2))
    return np.array(rows, dtype=float).reshape(-1, 8)


def critical_dt(safety=0.7):
    """safety * 2/omega_max, omega_max^2 bounded by Gershgorin's theorem on M^-1/2 K M^-1/2.

    K holds each contact's kn along n and ks along the tangent, coupled to both disks' spins
    (lever R); fixed bodies (walls) have infinite mass. YADE's PWaveTimeStep and
    GlobalStiffnessTimeStepper miss overridden and stress-free bond stiffness, hence this.
    """
    c = _contact_arrays()
    nb = len(O.bodies)
    mass = np.full(nb, np.inf)
    inertia = np.full(nb, np.inf)
    for b in O.bodies:
        if b.id in CBM["disks"]:
            mass[b.id] = b.state.mass
            inertia[b.id] = b.state.inertia[2]
    if len(c) == 0:
        # no contact: bound from a single disk on a contact of the stiffest possible kind
        p = CBM["params"] or {"E_c": 1e10}
        k = 2.0 * p["E_c"] * T
        return safety * 2.0 * math.sqrt(np.min(mass) / k)
    a, b = c[:, 0].astype(int), c[:, 1].astype(int)
    kn, ks, nx, ny, ra, rb = c[:, 2], np.abs(c[:, 3]), c[:, 4], c[:, 5], c[:, 6], c[:, 7]
    sx, sy = -ny, nx
    ima, imb = 1.0 / np.sqrt(mass[a]), 1.0 / np.sqrt(mass[b])
    ija, ijb = 1.0 / np.sqrt(inertia[a]), 1.0 / np.sqrt(inertia[b])
    # scaled constraint vectors, DOF order (xa, ya, ta, xb, yb, tb)
    gn = np.stack([-nx * ima, -ny * ima, 0 * nx, nx * imb, ny * imb, 0 * nx], axis=1)
    gs = np.stack([-sx * ima, -sy * ima, -ra * ija, sx * imb, sy * imb, -rb * ijb], axis=1)
    row = kn[:, None] * np.abs(gn) * np.abs(gn).sum(1)[:, None] \
        + ks[:, None] * np.abs(gs) * np.abs(gs).sum(1)[:, None]
    acc = np.zeros(3 * nb)
    for k, (body, off) in enumerate(((a, 0), (a, 1), (a, 2), (b, 0), (b, 1), (b, 2))):
        acc += np.bincount(3 * body + off, weights=row[:, k], minlength=3 * nb)
    wmax = math.sqrt(float(acc.max()))
    return safety * 2.0 / wmax


def set_dt(safety=0.7):
    O.dt = critical_dt(safety)
    return O.dt


def bond_state():
    """(intact, broken in tension, broken in shear) of the bonds made by bond_contacts.

    YADE does not report how a bond broke. A bond still present but broken broke in shear (a
    tensile break always separates the disks and removes the contact). A removed bond is given the
    mode that was closer to its limit when last seen; call this at every sample to keep that
    record fresh.
    """
    p = CBM["params"]
    bonds = CBM["bonds"]
    intact = 0
    gone = []
    for key, util in bonds.items():
        i = O.interactions[key[0], key[1]] if O.interactions.has(key[0], key[1]) else None
        if i is None or not i.isReal:
            gone.append((key, "normal" if util[0] >= util[1] else "shear"))
            continue
        ph = i.phys
        if ph.cohesionBroken:
            ph.tangensOfFrictionAngle = p["mu"]  # see _bonded_friction
            gone.append((key, "shear"))
            continue
        intact += 1
        n_lim, s_lim = ph.normalAdhesion, ph.shearAdhesion
        fn = ph.kn * (i.geom.penetrationDepth - ph.unp)
        ph.tangensOfFrictionAngle = _bonded_friction(p["mu"], s_lim, fn)
        util[0] = -fn / n_lim if n_lim > 0 else 0.0
        util[1] = ph.shearForce.norm() / s_lim if s_lim > 0 else 0.0
    for key, mode in gone:
        del bonds[key]
        CBM["broken_" + mode] += 1
    return intact, CBM["broken_normal"], CBM["broken_shear"]


def coordination(ids=None):
    """Disk-disk contacts per disk (walls not counted); rattlers are disks with < 3 contacts."""
    ids = set(CBM["disks"]) if ids is None else set(ids)
    count = dict.fromkeys(ids, 0)
    nc = 0
    for i in O.interactions:
        if i.isReal and i.id1 in count and i.id2 in count:
            count[i.id1] += 1
            count[i.id2] += 1
            nc += 1
    n = len(ids)
    z = np.array(list(count.values()), dtype=float)
    keep = z >= 3
    out = {"all": 2.0 * nc / n if n else 0.0, "n_contacts": nc, "n_disks": n,
           "n_rattlers": int((~keep).sum()),
           "no_rattlers": float(z[keep].mean()) if keep.any() else 0.0}
    return out


def kinetic_energy():
    e = 0.0
    for bid in CBM["disks"]:
        s = O.bodies[bid].state
        e += 0.5 * s.mass * s.vel.squaredNorm() + 0.5 * s.inertia[2] * s.angVel[2] ** 2
    return e


def elastic_energy():
    """Energy stored in the disk-disk contacts (YADE sums Fn^2/2kn + Fs^2/2ks in C++), J."""
    law = CBM.get("law2coh")
    return law.normElastEnergy() + law.shearElastEnergy() if law is not None else 0.0


def divergence_reason(xmin, xmax, ymin, ymax, ke_limit=None, margin=0.5, ke_ratio=100.0):
    """'' while the run looks sane, else why not.

    NaN positions; a disk outside the specimen box grown by `margin` of its size on every side;
    non-finite kinetic energy; kinetic energy above `ke_limit` (J, if given); kinetic energy above
    `ke_ratio` times the largest elastic energy the contacts have stored so far (a quasi-static
    test turns stored energy into motion only in part, a numerical instability grows without bound).
    """
    w, h = xmax - xmin, ymax - ymin
    lo_x, hi_x = xmin - margin * w, xmax + margin * w
    lo_y, hi_y = ymin - margin * h, ymax + margin * h
    ke = 0.0
    for bid in CBM["disks"]:
        s = O.bodies[bid].state
        px, py = s.pos[0], s.pos[1]
        if not (math.isfinite(px) and math.isfinite(py)):
            return "NaN position of disk %d at step %d" % (bid, O.iter)
        if px < lo_x or px > hi_x or py < lo_y or py > hi_y:
            return "disk %d left the specimen (%.3g, %.3g) at step %d" % (bid, px, py, O.iter)
        ke += 0.5 * s.mass * s.vel.squaredNorm() + 0.5 * s.inertia[2] * s.angVel[2] ** 2
    if not math.isfinite(ke):
        return "non-finite kinetic energy at step %d" % O.iter
    if ke_limit is not None and ke > ke_limit:
        return "kinetic energy %.3g J above the limit %.3g J at step %d" % (ke, ke_limit, O.iter)
    e_el = elastic_energy()
    if math.isfinite(e_el):
        CBM["e_el_max"] = max(CBM.get("e_el_max", 0.0), e_el)
    e_max = CBM.get("e_el_max", 0.0)
    if e_max > 0 and ke > ke_ratio * e_max:
        return ("kinetic energy %.3g J is %.0f times the largest stored elastic energy at step %d: "
                "numerically unstable (reduce dt_safety)" % (ke, ke / e_max, O.iter))
    return ""


def wall_stress(wall_id, axis, length):
    """Normal stress a wall carries, N/(length*T), positive in compression."""
    return abs(O.forces.f(wall_id)[axis]) / (length * T)

import h5py
import yade.config

R1, R2 = float(SPEC["r1"]), float(SPEC["r2"])
E_C, KK = float(SPEC["E_c"]), float(SPEC["kk"])
SCN, TCS, MU = float(SPEC["sigma_cn"]), float(SPEC["tau_cs"]), float(SPEC["mu"])
RHO = float(SPEC["density"])
AREA = 2.0 * min(R1, R2) * T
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
    tmp = OUTPUT + ".tmp"
    with h5py.File(tmp, "w") as f:
        for name, (rows, attrs) in RESULTS.items():
            g = f.create_group(name)
            for k, col in enumerate(("un", "us", "fn", "fs", "bonded", "kn", "ks", "alive")):
                g.create_dataset(col, data=rows[:, k] if len(rows) else np.zeros(0))
            for k, v in attrs.items():
                g.attrs[k] = v
        for k, v in dict(status=status, reason=reason, kind="two_disk", spec=json.dumps(SPEC, sort_keys=True),
                         yade_version=str(yade.config.version), template_hash=TEMPLATE_HASH,
                         kn=KN, ks=KS, area=AREA, du=DU, wall_time=time.time() - T0).items():
            f.attrs[k] = v
    os.replace(tmp, OUTPUT)


try:
    run_cases()
    save("ok", "")
except Exception as err:
    save("failed", "%s: %s" % (type(err).__name__, err))
    raise
