# slt-spec: {"E_gen":100000000.0,"damping":0.8,"damping_grow":0.3,"density":2650.0,"grow_stages":10,"grow_steps":200,"height":0.008,"kind":"packing","max_steps":200000,"porosity":0.16,"ratio":1.67,"rmin":0.0002,"seed":1,"settle_steps":100,"shrink":0.5,"unb_tol":0.03,"width":0.008}
# slt-output: /abs/out/packing.h5
# ---------------------------------------------------------------------------------------------
# packing.py.j2 -- specimen genesis (slt). Context: spec_json (canonical JSON of the packing spec,
# built by slt_cli.engine.genesis.packing_spec), output (absolute path of packing.h5), run_key,
# template_hash, thickness (m, for the CBM include). Every parameter is read from the spec below,
# so the script reruns by hand.
#
# With "lattice": "hex" in the spec the packing is instead the verification lattice (hex_lattice below:
# equal disks of radius rmin on a triangular lattice, docs/cbm-on-yade.md "Verification packing").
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
RUN_KEY = "<hash>"
TEMPLATE_HASH = "<hash>"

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

from yade.wrapper import Ig2_Sphere_Sphere_ScGeom  # genesis needs no bond geometry
import yade.config

W, H = float(SPEC["width"]), float(SPEC["height"])
RMIN, RMAX = float(SPEC["rmin"]), float(SPEC["rmin"]) * float(SPEC["ratio"])
POROSITY = float(SPEC["porosity"])
SEED = int(SPEC["seed"])
GENESIS_MU = float(SPEC.get("genesis_friction", 0.0))  # disk friction while growing (0: frictionless)
GENESIS_KK = 1.0 if GENESIS_MU else 1e9  # kn/ks: a frictional genesis needs a shear stiffness (ks = kn)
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
    def fill(f):
        g = f.create_group("disks")
        for name, v in (("x", x), ("y", y), ("r", r)):
            g.create_dataset(name, data=np.asarray(v, dtype="f8"))
        attrs = dict(width=W, height=H, porosity=porosity, coordination=coord, n_disks=len(r),
                     seed=SEED, status=status, reason=reason, spec=json.dumps(SPEC, sort_keys=True, separators=(",", ":")),
                     run_key=RUN_KEY, yade_version=str(yade.config.version),
                     template_hash=TEMPLATE_HASH, steps=int(O.iter), wall_time=time.time() - T0,
                     dt=float(O.dt))
        attrs.update(EXTRA)
        set_attrs(f, attrs)

    write_h5(OUTPUT, fill)


EXTRA = {}
VERBOSE = bool(os.environ.get("SLT_VERBOSE"))
HEX_OVERLAP = 1e-4   # lattice neighbours sit 2R(1 - HEX_OVERLAP) apart: every contact exists, forces tiny


def hex_lattice(width, height, radius, overlap=HEX_OVERLAP):
    """Centres of a triangular lattice of equal disks inside width x height, rows along x.

    Even rows hold nx disks, odd rows nx - 1 shifted by one spacing/2; ny is odd so that the top and
    bottom rows, which the platens touch, are full rows. Returns x, y, r and the lattice's box (w, h).
    """
    d = 2.0 * radius * (1.0 - overlap)
    dy = d * math.sqrt(3.0) / 2.0
    nx = max(2, int(math.floor((width - 2.0 * radius) / d)) + 1)
    ny = max(3, int(math.floor((height - 2.0 * radius) / dy)) + 1)
    ny -= 1 - ny % 2
    xs, ys = [], []
    for j in range(ny):
        for i in range(nx - j % 2):
            xs.append(radius + 0.5 * d * (j % 2) + i * d)
            ys.append(radius + j * dy)
    box = (2.0 * radius + (nx - 1) * d, 2.0 * radius + (ny - 1) * dy)
    return np.array(xs), np.array(ys), np.full(len(xs), float(radius)), box


def lattice_genesis():
    """The hex lattice: its contacts found by one vanishing step (nothing moves), then saved."""
    global W, H
    x, y, r, (W, H) = hex_lattice(float(SPEC["width"]), float(SPEC["height"]), RMIN)
    ids = add_disks(x, y, r, DENSITY, E_c=E_GEN, kk=1e9, mu=0.0)
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                                 [Law2_ScGeom_FrictPhys_CundallStrack()]),
                 NewtonIntegrator(damping=0.0, gravity=(0, 0, 0))]
    O.dt = 1e-15
    O.step()
    co = coordination(ids)
    porosity = 1.0 - float(np.sum(math.pi * r ** 2)) / (W * H)
    EXTRA.update(lattice="hex", coordination_no_rattlers=co["no_rattlers"], n_rattlers=co["n_rattlers"],
                 n_contacts=co["n_contacts"], stress=contact_stress(ids), E_gen=E_GEN, overlap_mean=HEX_OVERLAP * 2,
                 rmin_found=RMIN, rmax_found=RMIN)
    print("slt-genesis: hex lattice of %d disks, %.4g x %.4g m, porosity %.4f, coordination %.3f"
          % (len(ids), W, H, porosity, co["all"]))
    save("ok", "", x, y, r, co["all"], porosity)


def genesis():
    radii = draw_radii()
    x, y = place(radii)
    if VERBOSE:
        print("placed %d disks in %.2f s" % (len(radii), time.time() - T0))
    # genesis contacts: every disk-disk kn = E_GEN*T, friction GENESIS_MU (0 by default); walls frictionless
    # (materials made at the drawn radii: young = E_GEN*T/R gives kn = E_GEN*T at full size)
    ids = add_disks(x, y, radii, DENSITY, E_c=E_GEN, kk=GENESIS_KK, mu=GENESIS_MU)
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
        # equal disks (Rmax/Rmin ~ 1) order into lattice patches instead of jamming at n = 0.16
        # (measured: Rmin 0.1 and 0.2 mm, ratio 1 -> coordination 0.1); friction while growing jams them
        raise RuntimeError("porosity %.3f is looser than these disks jam without friction: coordination "
                           "%.2f; use a denser porosity, or --genesis-friction 0.25 (equal disks need it)"
                           % (porosity, co["all"]))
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
    lattice_genesis() if SPEC.get("lattice") == "hex" else genesis()
except Exception as err:  # a failed genesis is a result with its reason, not a crash
    save("failed", "%s: %s" % (type(err).__name__, err))
    print("slt-genesis failed: %s" % err, file=sys.stderr)
    sys.exit(1)
