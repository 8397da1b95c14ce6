# slt-spec: {"E_gen":100000000.0,"damping":0.8,"damping_grow":0.3,"density":2650.0,"grow_stages":10,"grow_steps":200,"height":0.008,"kind":"packing","max_steps":200000,"porosity":0.16,"ratio":1.67,"rmin":0.0002,"seed":1,"settle_steps":100,"shrink":0.5,"unb_tol":0.03,"width":0.008}
# slt-output: /abs/out/packing.h5
# ---------------------------------------------------------------------------------------------
# packing.py.j2 -- specimen genesis (slt). Context: spec_json (canonical JSON of the packing spec,
# built by slt_cli.engine.genesis.packing_spec), output (absolute path of packing.h5), run_key,
# template_hash. Every parameter is read from the spec below, so the script reruns by hand.
#
# Procedure (PFC-like radius expansion, see docs/cbm-on-yade.md):
#   1. radii uniform in [rmin, ratio*rmin] drawn until the disks cover (1 - porosity)*W*H, so the
#      2D porosity 1 - sum(pi r^2)/(W H) is the target (to within one disk);
#   2. random sequential placement at shrink*radius (non-overlapping) in the W x H box;
#   3. frictionless growth back to the drawn radii in a rigid, frictionless box (4 walls) with low
#      damping (damping_grow) so that the disks rearrange densely;
#   4. settling with damping until the unbalanced force ratio < unb_tol. The box is then past
#      jamming: every non-rattler disk is held by small overlaps (mean overlap/R reported). The
#      isotropic stress of this state (attribute `stress`, with contact stiffness kn = E_gen*T) is
#      not the test's: bond_contacts(kn_lock=lock_kn(packing, sigma0)) rescales the locked-in
#      contact forces to the isotropic stress sigma0 (default 0.1 MPa) when the bonds are made.
#   5. writes /disks/x, y, r and the attributes of docs/architecture.md (+ stress, E_gen,
#      coordination_no_rattlers, n_rattlers, n_contacts, overlap_mean) to packing.h5.
# ---------------------------------------------------------------------------------------------
import json
import os
import sys
import time

SPEC = json.loads("{\"E_gen\":100000000.0,\"damping\":0.8,\"damping_grow\":0.3,\"density\":2650.0,\"grow_stages\":10,\"grow_steps\":200,\"height\":0.008,\"kind\":\"packing\",\"max_steps\":200000,\"porosity\":0.16,\"ratio\":1.67,\"rmin\":0.0002,\"seed\":1,\"settle_steps\":100,\"shrink\":0.5,\"unb_tol\":0.03,\"width\":0.008}")
OUTPUT = "/abs/out/packing.h5"
RUN_KEY = "fc0c22e359826cc7"
TEMPLATE_HASH = "<hash>"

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

from yade.wrapper import Ig2_Sphere_Sphere_ScGeom  # genesis needs no bond geometry
import yade.config

import h5py

W, H = float(SPEC["width"]), float(SPEC["height"])
RMIN, RMAX = float(SPEC["rmin"]), float(SPEC["rmin"]) * float(SPEC["ratio"])
POROSITY = float(SPEC["porosity"])
SEED = int(SPEC["seed"])
E_GEN = float(SPEC["E_gen"])
DENSITY = float(SPEC["density"])
SHRINK = float(SPEC["shrink"])
MAX_STEPS = int(SPEC["max_steps"])
UNB_TOL = float(SPEC["unb_tol"])

T0 = time.time()
rng = np.random.default_rng(SEED)


def draw_radii():
    target = (1.0 - POROSITY) * W * H
    out, area = [], 0.0
    while area < target:
        r = rng.uniform(RMIN, RMAX, 256)
        for ri in r:
            if area >= target:
                break
            out.append(ri)
            area += math.pi * ri * ri
    return np.array(out)


def place(radii):
    """Random sequential addition of the shrunken disks, largest first, on a hash grid."""
    rs = radii * SHRINK
    order = np.argsort(-rs, kind="stable")
    cell = 2.0 * rs.max()
    nx, ny = max(1, int(W / cell)), max(1, int(H / cell))
    cw, ch = W / nx, H / ny
    grid = {}
    x = np.zeros(len(rs))
    y = np.zeros(len(rs))
    for k in order:
        r = rs[k]
        for attempt in range(100000):
            px = rng.uniform(r, W - r)
            py = rng.uniform(r, H - r)
            cx, cy = int(px / cw), int(py / ch)
            ok = True
            for gx in range(cx - 1, cx + 2):
                for gy in range(cy - 1, cy + 2):
                    for j in grid.get((gx, gy), ()):
                        if (x[j] - px) ** 2 + (y[j] - py) ** 2 < (rs[j] + r) ** 2:
                            ok = False
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                break
        else:
            raise RuntimeError("could not place disk %d at shrink %.2f" % (k, SHRINK))
        x[k], y[k] = px, py
        grid.setdefault((cx, cy), []).append(k)
    return x, y


def wall_stresses(walls):
    sx = 0.5 * (abs(O.forces.f(walls[0])[0]) + abs(O.forces.f(walls[1])[0])) / (H * T)
    sy = 0.5 * (abs(O.forces.f(walls[2])[1]) + abs(O.forces.f(walls[3])[1])) / (W * T)
    return sx, sy


def contact_stress(ids):
    """Mean isotropic stress of the disk-disk contacts, sum(Fn*L)/(2*W*H*T), compression positive."""
    tot = 0.0
    for i in O.interactions:
        if i.isReal and i.id1 in CBM["disks"] and i.id2 in CBM["disks"]:
            b1, b2 = O.bodies[i.id1], O.bodies[i.id2]
            branch = (b2.state.pos - b1.state.pos).norm()
            tot += i.phys.normalForce.norm() * branch
    return tot / (2.0 * W * H * T)


def save(status, reason, x=(), y=(), r=(), coord=float("nan"), porosity=float("nan")):
    tmp = OUTPUT + ".tmp"
    os.makedirs(os.path.dirname(OUTPUT) or ".", exist_ok=True)
    with h5py.File(tmp, "w") as f:
        g = f.create_group("disks")
        for name, v in (("x", x), ("y", y), ("r", r)):
            g.create_dataset(name, data=np.asarray(v, dtype="f8"))
        attrs = dict(width=W, height=H, porosity=porosity, coordination=coord, n_disks=len(r),
                     seed=SEED, status=status, reason=reason, spec=json.dumps(SPEC, sort_keys=True, separators=(",", ":")),
                     run_key=RUN_KEY, yade_version=str(yade.config.version),
                     template_hash=TEMPLATE_HASH, steps=int(O.iter), wall_time=time.time() - T0,
                     dt=float(O.dt))
        attrs.update(EXTRA)
        for k, v in attrs.items():
            f.attrs[k] = v
    os.replace(tmp, OUTPUT)


EXTRA = {}
VERBOSE = bool(os.environ.get("SLT_VERBOSE"))


def genesis():
    radii = draw_radii()
    x, y = place(radii)
    if VERBOSE:
        print("placed %d disks in %.2f s" % (len(radii), time.time() - T0))
    # genesis contacts: every disk-disk kn = E_GEN*T, frictionless; walls frictionless
    # (materials made at the drawn radii: young = E_GEN*T/R gives kn = E_GEN*T at full size)
    ids = add_disks(x, y, radii, DENSITY, E_c=E_GEN, kk=1e9, mu=0.0)
    for b, r in zip(ids, radii):
        O.bodies[b].shape.radius = float(r) * SHRINK
    walls = [add_wall(0.0, 0, 1, 0.0, E_GEN), add_wall(W, 0, -1, 0.0, E_GEN),
             add_wall(0.0, 1, 1, 0.0, E_GEN), add_wall(H, 1, -1, 0.0, E_GEN)]
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                        [Ip2_FrictMat_FrictMat_FrictPhys()],
                        [Law2_ScGeom_FrictPhys_CundallStrack()]),
        NewtonIntegrator(damping=float(SPEC["damping_grow"]), gravity=(0, 0, 0)),
    ]
    # dt: Gershgorin bound 2/sqrt(2*z*kn/m) for z = 6 contacts of kn = E_GEN*T on the lightest disk
    #  (masses are those of the drawn radii), times 0.6 for walls (2 kn) and crowding
    m_min = DENSITY * math.pi * RMIN ** 2 * T
    O.dt = 0.6 * 2.0 / math.sqrt(12.0 * E_GEN * T / m_min)
    # 3. growth back to the drawn radii in grow_stages stages: the disks then cover exactly
    #    (1 - porosity) of the box, past jamming, so every disk is held by overlapping neighbours
    n_grow = int(SPEC["grow_stages"])
    per_stage = int(SPEC["grow_steps"])
    f = (1.0 / SHRINK) ** (1.0 / n_grow)
    for k in range(n_grow):
        utils.growParticles(f, updateMass=False)
        O.run(per_stage, True)
    for b, r in zip(ids, radii):
        O.bodies[b].shape.radius = float(r)  # no round-off drift from the repeated growth
    if VERBOSE:
        print("grown in %d steps, %.2f s" % (O.iter, time.time() - T0))
    # 4. settle (damping SPEC["damping"]) until the unbalanced force ratio is below unb_tol
    O.engines[-1].damping = float(SPEC["damping"])
    settle = int(SPEC["settle_steps"])
    while True:
        O.run(settle, True)
        unb = utils.unbalancedForce()
        sx, sy = wall_stresses(walls)
        if VERBOSE:
            print("settle", O.iter, "%.4g %.4g" % (sx, sy), "%.4g" % unb, "%.1f s" % (time.time() - T0))
        if unb == unb and unb < UNB_TOL:
            break
        if O.iter > MAX_STEPS:
            raise RuntimeError("no equilibrium after %d steps (unbalanced force ratio %.3g)"
                               % (O.iter, unb))
    xs = np.array([O.bodies[i].state.pos[0] for i in ids])
    ys = np.array([O.bodies[i].state.pos[1] for i in ids])
    rs = np.array(radii, dtype=float)
    co = coordination(ids)
    pds = [i.geom.penetrationDepth / min(O.bodies[i.id1].shape.radius, O.bodies[i.id2].shape.radius)
           for i in O.interactions if i.isReal and i.id1 in CBM["disks"] and i.id2 in CBM["disks"]]
    overlap = float(np.mean(pds)) if pds else 0.0
    porosity = 1.0 - float(np.sum(math.pi * rs ** 2)) / (W * H)
    if co["all"] < 3.0:
        raise RuntimeError("porosity %.3f is looser than frictionless disks jam: coordination %.2f; "
                           "use a porosity of 0.18 or less" % (porosity, co["all"]))
    s_in = contact_stress(ids)
    EXTRA.update(coordination_no_rattlers=co["no_rattlers"], n_rattlers=co["n_rattlers"],
                 n_contacts=co["n_contacts"], stress=s_in, wall_stress_x=sx, wall_stress_y=sy,
                 unbalanced=unb, overlap_mean=overlap, E_gen=E_GEN,
                 rmin_found=float(rs.min()), rmax_found=float(rs.max()))
    print("slt-genesis: %d disks, porosity %.4f, coordination %.3f (%.3f without %d rattlers), "
          "stress %.3g Pa, mean overlap/R %.4f, %d steps, %.2f s"
          % (len(ids), porosity, co["all"], co["no_rattlers"], co["n_rattlers"], s_in,
             overlap, O.iter, time.time() - T0))
    save("ok", "", xs, ys, rs, co["all"], porosity)


try:
    genesis()
except Exception as err:  # a failed genesis is a result with its reason, not a crash
    save("failed", "%s: %s" % (type(err).__name__, err))
    print("slt-genesis failed: %s" % err, file=sys.stderr)
    sys.exit(1)
