# slt-spec: {"kind":"ucs","loading":{"aspect":1.0,"confining":0.0,"elastic_only":0.0,"normal_stress":0.0},"micro":{"E_c":10000000000.0,"damping":0.7,"density":2650.0,"kk":3.5,"mu":1.7,"porosity":0.16,"ratio":1.67,"rmin":0.0002,"rolling_friction":0.5,"rolling_stiffness":1.0,"sigma_cn":20000000.0,"tau_cs":50000000.0},"numerics":{"dt_safety":0.7,"post_peak":0.7,"rate_factor":1.0},"packing_key":"0123456789abcdef","profile":"smoke","scene":{"E_est":5617977528.089889,"bond_gap":0.0,"eps_peak_est":0.0055179999999999995,"grip":0.000668,"height":0.01,"locked_stress":100000.0,"sample_time":6.294664407257944e-06,"strain_limit":0.033108,"strain_rate":8.766154385669193,"strength_est":31000000.0,"transit_time":6.294664407257944e-06,"transits_to_peak":100.0,"velocity":0.08766154385669193,"wave_speed":1588.6470434340692,"width":0.01},"seed":1}
# slt-output: /slt-out/runs/fedcba9876543210/result.h5
# slt-run-key: fedcba9876543210
# Rendered by slt from yade_templates/ucs.py.j2; rerun by hand with
#   OMP_NUM_THREADS=1 PYTHONPATH=/usr/lib/x86_64-linux-gnu/yade-double/py /usr/bin/python3.11 script.py
# Self-contained: imports only yade, numpy, h5py and the standard library.
# A test template includes this block and keeps only what is its own: its loading, what it samples
# and its stop. Here: the set-up (set_up), the loading stage's sampling loop (sample_loop) and the
# result file (finish); the CBM include (_cbm.py.j2) comes last.
import json
import math
import time

import numpy as np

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


SPEC = json.loads(r'''{"kind":"ucs","loading":{"aspect":1.0,"confining":0.0,"elastic_only":0.0,"normal_stress":0.0},"micro":{"E_c":10000000000.0,"damping":0.7,"density":2650.0,"kk":3.5,"mu":1.7,"porosity":0.16,"ratio":1.67,"rmin":0.0002,"rolling_friction":0.5,"rolling_stiffness":1.0,"sigma_cn":20000000.0,"tau_cs":50000000.0},"numerics":{"dt_safety":0.7,"post_peak":0.7,"rate_factor":1.0},"packing_key":"0123456789abcdef","profile":"smoke","scene":{"E_est":5617977528.089889,"bond_gap":0.0,"eps_peak_est":0.0055179999999999995,"grip":0.000668,"height":0.01,"locked_stress":100000.0,"sample_time":6.294664407257944e-06,"strain_limit":0.033108,"strain_rate":8.766154385669193,"strength_est":31000000.0,"transit_time":6.294664407257944e-06,"transits_to_peak":100.0,"velocity":0.08766154385669193,"wave_speed":1588.6470434340692,"width":0.01},"seed":1}''')
OUTPUT = "/slt-out/runs/fedcba9876543210/result.h5"
PACKING = "/slt-out/packings/0123456789abcdef/packing.h5"
PACKING_KEY = "0123456789abcdef"
RUN_KEY = "fedcba9876543210"
TEMPLATE_HASH = "golden"
KIND = "ucs"
SEED = 1
DAMPING = 0.7              # Cundall local damping (PFC's usual 0.7)
DT_SAFETY = 0.7          # dt = DT_SAFETY * critical dt from the real contact stiffnesses
POST_PEAK = 0.7          # stop once the stress fell to this fraction of its peak
STRAIN_RATE = 8.766154385669193      # 1/s, from the quasi-static criterion (slt_cli/engine/scenes.py)
VELOCITY = 0.08766154385669193            # m/s, platen speed = STRAIN_RATE * loaded length
EPS_PEAK_EST = 0.0055179999999999995    # rough peak strain, only for sampling and limits
E_EST = 5617977528.089889                  # Pa, rough Young's modulus (table 9's K_E), for servo gains
STRENGTH_EST = 31000000.0    # rough peak stress (Pa), only for the stop rule's noise floor
STRAIN_LIMIT = 0.033108    # stop here whatever happens
SAMPLE_TIME = 6.294664407257944e-06      # s of simulated time between rows of /series
TRANSIT_TIME = 6.294664407257944e-06    # s, estimated P-wave transit time along the loaded length
WAVE_SPEED = 1588.6470434340692        # m/s, estimated P-wave speed; a disk faster than half of it = divergence
ELASTIC_ONLY = False
KE_LIMIT = None                      # set once the disks' mass is known (see ke_limit)
T0 = time.time()

SERIES_NAMES = ["time", "steps", "axial_strain", "axial_stress", "lateral_strain", "lateral_stress",
                "broken_normal", "broken_shear", "unbalanced", "kinetic"]


class Diverged(RuntimeError):
    """The integration blew up: the reason goes to the HDF5 file, status failed."""


class Series:
    """Rows of the time series; every row has every column (NaN where a test has no value)."""

    def __init__(self, names):
        self.names = list(names)
        self.rows = {n: [] for n in self.names}

    def add(self, **values):
        for n in self.names:
            self.rows[n].append(float(values.get(n, float("nan"))))

    def __len__(self):
        return len(self.rows[self.names[0]])

    def last(self, name):
        return self.rows[name][-1] if self.rows[name] else float("nan")


def yade_version():
    try:
        import yade.config
        return str(yade.config.version)
    except Exception:
        return "unknown"


def write_result(status, reason, series, specimen, steps, dt, extra=None, arrays=None):
    """The run's HDF5 file, written atomically (write_h5)."""
    def fill(f):
        set_attrs(f, dict(status=status, reason=reason, kind=KIND,
                          spec=json.dumps(SPEC, sort_keys=True, separators=(",", ":")), run_key=RUN_KEY,
                          seed=SEED, yade_version=yade_version(), template_hash=TEMPLATE_HASH,
                          steps=int(steps), dt=float(dt), wall_time=time.time() - T0,
                          cpu_time=time.process_time(), cpu_stepping=CPU["stepping"]))
        set_attrs(f, extra or {})
        g = f.create_group("series")
        for n in series.names:
            g.create_dataset(n, data=np.asarray(series.rows[n], dtype="f8"))
        s = f.create_group("specimen")
        set_attrs(s, specimen)
        for name, data in (arrays or {}).items():  # disks and bonds (compressed: a fast UCS is ~2300 disks)
            s.create_dataset(name, data=data, compression="gzip", shuffle=True)

    write_h5(OUTPUT, fill)


class PeakStop:
    """Post-peak and strain-limit stop rule on one stress-strain pair.

    The peak counts only once the stress reached a few percent of the estimated strength, so
    numerical noise at the start cannot look like a post-peak drop.
    """

    def __init__(self, post_peak, strain_limit, floor):
        self.post_peak = post_peak
        self.strain_limit = strain_limit
        self.floor = floor
        self.peak = 0.0

    def __call__(self, stress, strain):
        """'post-peak', 'strain-limit' or None; Diverged on a non-finite reading."""
        if not (math.isfinite(stress) and math.isfinite(strain)):
            raise Diverged("stress or strain is not finite (%r, %r)" % (stress, strain))
        self.peak = max(self.peak, stress)
        if self.peak > self.floor and stress < self.post_peak * self.peak:
            return "post-peak"
        if strain > self.strain_limit:
            return "strain-limit"
        return None


def check_divergence(box):
    """Raise Diverged with the CBM include's reason (NaN, disks gone, runaway kinetic energy)."""
    why = divergence_reason(*box, ke_limit=KE_LIMIT)
    if why:
        raise Diverged("diverged: " + why + " (time step too large or loading too fast?)")


MICRO = SPEC["micro"]
PLATEN_FRICTION = 0.0   # friction coefficient of the loading platens (option, default 0)
PLATENS = ("bottom", "top")              # the walls that load the specimen (walls_on)
BOND_GAP = 0.0            # bond pairs closer than this fraction of R1+R2 (packing's tolerance)
CLUSTER_SIZE = 0.0    # mean disks per grain cluster (0: no clusters)
CLUSTER_STRENGTH = 1.0  # bonds inside a cluster carry this times sigma_cn and tau_cs
LOCKED_STRESS = 100000.0  # Pa: the genesis overlaps become contact forces of this isotropic stress
SPECIMEN = {"packing_key": PACKING_KEY}   # /specimen attributes, filled as the run goes
RELAX = {"gap": 0.0}


def remove_overlaps(packing):
    """Shrink each disk by half its largest genesis overlap so that bonded pairs start touching.

    Why: a bond made on an overlap d0 keeps zero force there through unp, but once it breaks and the
    disks part, the contact is deleted; when they meet again YADE makes a fresh contact with unp = 0
    and the whole overlap pushes, releasing 1/2 kn d0^2 per contact.  With genesis overlaps of ~2% of R
    this fed shear-failure cascades (tau_cs/sigma_cn = 0.25: 700 bonds broke at once, a 26 MPa impact
    spike) and kinetic-energy runaways (mu = 10).  The radii change by the overlap (~1% of R; the
    specimen attributes record it and the porosity is recomputed); the pairs that overlapped are
    then bonded across their new (tiny) gaps, stress-free.
    """
    x, y, r = packing["x"], packing["y"], np.array(packing["r"], dtype=float)
    n = len(r)
    worst = np.zeros(n)
    pairs = []
    chunk = max(1, int(2e6 // max(n, 1)))
    for a in range(0, n, chunk):
        b = min(n, a + chunk)
        d = np.hypot(x[a:b, None] - x[None, :], y[a:b, None] - y[None, :])
        ov = r[a:b, None] + r[None, :] - d
        idx = np.arange(a, b)
        ov[idx - a, idx] = -np.inf
        worst[a:b] = np.maximum(ov.max(axis=1), 0.0)
        i, j = np.nonzero(ov > 0)
        keep = (i + a) < j
        pairs.append((i[keep] + a, j[keep]))
    new_r = r - 0.5 * worst
    gap = 0.0
    for i, j in pairs:
        if len(i):
            g = np.hypot(x[i] - x[j], y[i] - y[j]) - new_r[i] - new_r[j]
            gap = max(gap, float(np.max(g / (new_r[i] + new_r[j]))))
    RELAX["gap"] = gap * 1.001 + 1e-9
    out = dict(packing, r=new_r)
    area = float(packing.get("width", 0)) * float(packing.get("height", 0))
    if area > 0:
        out["porosity"] = 1.0 - float(np.sum(math.pi * new_r ** 2)) / area
    RELAX.update(shrink_mean=float(np.mean(0.5 * worst / r)), shrink_max=float(np.max(0.5 * worst / r)),
                 porosity_packing=float(packing.get("porosity", float("nan"))))
    return out


def make_disks(packing):
    """The packing's disks with the CBM material; walls come next, then bond_and_time_step."""
    return add_disks(packing["x"], packing["y"], packing["r"], MICRO["density"], E_c=MICRO["E_c"],
                     kk=MICRO["kk"], mu=MICRO["mu"])


def wall(position, axis, sense, mu_wall=0.0):
    return add_wall(position, axis, sense=sense, mu_wall=mu_wall, E_c=MICRO["E_c"], kk=MICRO["kk"])


def bond_and_time_step(ids, specimen, width, height, packing):
    """Bond, set dt from the real stiffnesses, fill the specimen attributes; returns n_bonds."""
    global KE_LIMIT
    O.dt = 1e-9  # bond_contacts takes one vanishing step; the real dt comes next
    kn_lock = lock_kn(packing, LOCKED_STRESS) if "E_gen" in packing and "stress" in packing else None
    n_bonds = bond_contacts(MICRO["E_c"], MICRO["kk"], MICRO["sigma_cn"], MICRO["tau_cs"], MICRO["mu"],
                            gap=max(BOND_GAP, RELAX["gap"]), kn_lock=kn_lock)
    if CLUSTER_SIZE > 1:
        specimen.update(n_cluster_bonds=cluster_bonds(ids, CLUSTER_SIZE, CLUSTER_STRENGTH))
    O.dt = critical_dt(DT_SAFETY)
    KE_LIMIT = ke_limit(ids)
    z = coordination(ids)
    specimen.update(n_disks=len(ids), n_bonds=n_bonds, coordination=float(z["all"]),
                    coordination_no_rattlers=float(z["no_rattlers"]), n_rattlers=int(z["n_rattlers"]),
                    porosity=float(packing.get("porosity", float("nan"))), width=float(width),
                    height=float(height))
    specimen.update(bond_gap=max(BOND_GAP, RELAX["gap"]), radius_shrink_mean=RELAX.get("shrink_mean", 0.0),
                    radius_shrink_max=RELAX.get("shrink_max", 0.0),
                    porosity_packing=RELAX.get("porosity_packing", float("nan")))
    return n_bonds


CLUSTERS = {}  # disk id -> its cluster (cluster_bonds)


def cluster_bonds(ids, size, factor):
    """Grain clusters: the disks go to the nearest of len(ids)/size centres drawn from the packing seed,
    and every bond inside a cluster carries factor times the strengths; returns how many bonds.

    Why: a grain made of disks bonded more strongly than the grains are to each other breaks along the
    grain boundaries, so tension finds the weak paths while compression must break through grains
    (Potyondy & Cundall 2004's clusters; docs/strength-ratio.md). The stiffness stays the CBM's.
    """
    ids = sorted(ids)
    rng = np.random.default_rng([SEED, 7])
    centres = [int(c) for c in rng.choice(ids, size=max(1, int(round(len(ids) / size))), replace=False)]
    cx = np.array([O.bodies[c].state.pos[0] for c in centres])
    cy = np.array([O.bodies[c].state.pos[1] for c in centres])
    for d in ids:
        p = O.bodies[d].state.pos
        CLUSTERS[d] = int(np.argmin((cx - p[0]) ** 2 + (cy - p[1]) ** 2))
    inner = set()
    for (a, b), rec in CBM["bonds"].items():
        if CLUSTERS.get(a, -1) == CLUSTERS.get(b, -2):
            ph = O.interactions[a, b].phys
            ph.normalAdhesion *= factor
            ph.shearAdhesion *= factor
            rec[2], rec[3] = ph.normalAdhesion, ph.shearAdhesion
            inner.add((a, b))
    CBM["bond_table"] = [r[:4] + (r[4] * factor, r[5] * factor) if (r[0], r[1]) in inner else r
                         for r in CBM["bond_table"]]
    return len(inner)


class Scene:
    """A bonded specimen ready to load: its packing, disk ids, outer box, walls and bond count."""

    def __init__(self, packing, ids, box):
        self.packing, self.ids, self.box = packing, ids, box
        self.x_lo, self.x_hi, self.y_lo, self.y_hi = box
        self.width, self.height = box[1] - box[0], box[3] - box[2]
        self.walls, self.n_bonds = {}, 0


def set_up(walls=None, carve=None, boxes=False):
    """packing -> disks -> bounds -> walls -> engines -> bonds and dt, in this order (body ids and the
    bonding step's contacts follow it). carve(packing) keeps a part of it (the Brazilian disc);
    walls(scene) places the test's walls and returns them by name; boxes: it placed box bodies."""
    pk = remove_overlaps(load_packing(PACKING))
    if carve is not None:
        pk = carve(pk)
    ids = make_disks(pk)
    scene = Scene(pk, ids, specimen_bounds(ids))
    if walls is not None:
        scene.walls = walls(scene)
    O.engines = cbm_engines(DAMPING, boxes=boxes)
    scene.n_bonds = bond_and_time_step(ids, SPECIMEN, scene.width, scene.height, pk)
    return scene


SIDES = {"bottom": lambda s: ((0, s.y_lo, 0), 1, 1), "top": lambda s: ((0, s.y_hi, 0), 1, -1),
         "left": lambda s: ((s.x_lo, 0, 0), 0, 1), "right": lambda s: ((s.x_hi, 0, 0), 0, -1)}


def walls_on(*sides, mu=None):
    """A set_up walls step: walls touching the specimen's box on these sides, in order, with friction
    mu on those in PLATENS (the loading platens: PLATEN_FRICTION unless mu is given), none on the others."""
    def place(scene):
        return {side: wall(*SIDES[side](scene),
                           mu_wall=(PLATEN_FRICTION if mu is None else mu) if side in PLATENS else 0.0)
                for side in sides}
    return place


def grip(ids, velocity):
    """Hold disks rigidly and move them along y at velocity (the tension grips, the Brazilian jaws)."""
    for i in ids:
        state = O.bodies[i].state
        state.blockedDOFs = "xyzXYZ"
        state.angVel = Vector3(0, 0, 0)
        state.vel = Vector3(0, velocity, 0)


DT = {"min": None, "updates": 0, "samples": 0}
DT_FULL_EVERY = 20   # samples between full time-step bounds (critical_dt_since adds new contacts between)


def refresh_dt():
    """Contacts made during loading stiffen a disk (a small disk may go from 3 to 6 contacts): the
    critical step shrinks with them, so dt follows it down (never up) at every sample. The bound is
    updated with the contacts made since the last sample (critical_dt_since) and renewed in full
    every DT_FULL_EVERY samples (the full bound read every contact: 19 ms for 4 700 contacts)."""
    DT["samples"] += 1
    full = DT["samples"] % DT_FULL_EVERY == 0
    dt = critical_dt(DT_SAFETY) if full else critical_dt_since(DT_SAFETY)
    if dt < O.dt:
        O.dt = dt
        DT["updates"] += 1
    DT["min"] = O.dt if DT["min"] is None else min(DT["min"], O.dt)


def disk_mass(ids):
    return sum(O.bodies[i].state.mass for i in ids)


def ke_limit(ids):
    """Kinetic energy of every disk moving at 5% of the P-wave speed: far above any quasi-static state."""
    return 0.5 * disk_mass(ids) * (0.05 * WAVE_SPEED) ** 2


def positions(ids):
    """(n, 2) array of disk centres (from body_xy: all bodies' positions read once per step)."""
    x, y = body_xy()
    idx = np.asarray(ids, dtype=int)
    p = np.column_stack([x[idx], y[idx]])
    for e in CBM["ejected"]:  # an ejected fragment is no longer part of the specimen's strain
        p[idx == e[0]] = np.nan
    return p


def bulk_strain(p0, p):
    """Homogeneous strain of all disks (least squares on u = grad_u . x0 + c).

    Returns (eps_xx, eps_yy), extension positive; it excludes the disk-platen compliance
    that the platen strain contains, so Poisson's ratio comes from the same measure both ways.
    """
    keep = np.isfinite(p).all(axis=1) & np.isfinite(p0).all(axis=1)
    p0, p = p0[keep], p[keep]
    a = np.column_stack([p0[:, 0], p0[:, 1], np.ones(len(p0))])
    u = p - p0
    coef, _, _, _ = np.linalg.lstsq(a, u, rcond=None)
    return float(coef[0, 0]), float(coef[1, 1])


def control_every(dt):
    """Steps between servo updates: a tenth of a wave transit."""
    return max(1, int(round(0.1 * TRANSIT_TIME / dt)))


CPU = {"stepping": 0.0}   # process CPU seconds spent in advance(): the run's bare stepping


def advance(n):
    """n steps, synchronously: O.run(n, True) polls and costs ~40 ms per call, O.step() does not."""
    step = O.step
    t0 = time.process_time()
    for _ in range(n):
        step()
    CPU["stepping"] += time.process_time() - t0


def sample_every(dt):
    """Steps between rows of /series (at least 1, at most ~SAMPLE_TIME of simulated time)."""
    return max(1, int(round(SAMPLE_TIME / dt)))


def sample_loop(scene, step, measure, box=None, damage_stop=None):
    """The loading stage of every test: step() to the next sample, then fix the contacts made since,
    follow dt down, measure() -> (stress, strain, its columns of the row), count the broken bonds, add
    the row, check for divergence in box (the specimen's) and stop post-peak or at the strain limit;
    with damage_stop, also once that many bonds broke. Returns the root attributes (stop_reason)."""
    stop = PeakStop(POST_PEAK, STRAIN_LIMIT, floor=0.05 * STRENGTH_EST)
    while True:
        step()
        intact, bn, bs = scan_contacts()[1]   # fix_new_contacts and bond_state in one pass
        refresh_dt()
        stress, strain, row = measure()
        SERIES.add(time=O.time, steps=O.iter, broken_normal=bn, broken_shear=bs,
                   unbalanced=utils.unbalancedForce(), kinetic=kinetic_energy(), **row)
        check_divergence(box or scene.box)
        why = stop(stress, strain)
        if why is None and damage_stop is not None and bn + bs >= damage_stop:
            why = "elastic-range-measured"
        if why:
            return {"stop_reason": why}


def finish(run, series, specimen):
    """Run ``run()``; whatever happens, write the result file (status ok or failed + reason).

    ``series`` and ``specimen`` are filled by ``run`` as it goes, so a failed run keeps its rows.
    ``run`` returns a dict of extra root attributes (e.g. stop_reason).
    """
    extra = {}
    status, reason = "ok", ""
    try:
        extra = run() or {}
    except Diverged as err:
        status, reason = "failed", str(err)
    except Exception as err:  # a bug or a YADE error: record it, the runner reports it
        import traceback
        traceback.print_exc()
        status, reason = "failed", "error: %s: %s" % (type(err).__name__, err)
    try:
        steps, dt = O.iter, O.dt
    except Exception:
        steps, dt = 0, float("nan")
    if DT["min"] is not None:
        extra = dict(extra, dt_min=DT["min"], dt_updates=DT["updates"])
    extra = dict(extra, **ejected_attrs())
    try:
        arrays = specimen_arrays()
        if CLUSTERS:
            arrays["disks/cluster"] = np.array([CLUSTERS.get(d, -1) for d in CBM["disk_order"]
                                                if d in CBM["bonded_at"]], dtype="i4")
    except Exception as err:  # the result must be written whatever the specimen's state
        arrays, extra = {}, dict(extra, specimen_arrays_error=str(err))
    write_result(status, reason, series, specimen, steps, dt, extra, arrays)
    print("slt: %s %s%s (%d steps, %.1f s)" % (KIND, status, (": " + reason) if reason else "", steps,
                                              time.time() - T0))
    return status


# <_cbm.py.j2 included here>

# ---- uniaxial compression: two frictionless platens, free sides ----
SERIES = Series(SERIES_NAMES + ["axial_strain_bulk"])


def run():
    scene = set_up(walls=walls_on("bottom", "top"))
    bottom, top = scene.walls["bottom"], scene.walls["top"]
    area = scene.width * T
    # both platens move (half the speed each) so the specimen's centre stays put
    O.bodies[top].state.vel = Vector3(0, -0.5 * VELOCITY, 0)
    O.bodies[bottom].state.vel = Vector3(0, 0.5 * VELOCITY, 0)
    p0 = positions(scene.ids)
    every = sample_every(O.dt)

    def measure():
        h = O.bodies[top].state.pos[1] - O.bodies[bottom].state.pos[1]
        strain = (scene.height - h) / scene.height
        stress = 0.5 * (O.forces.f(top)[1] - O.forces.f(bottom)[1]) / area
        exx, eyy = bulk_strain(p0, positions(scene.ids))
        return stress, strain, dict(axial_strain=strain, axial_stress=stress, lateral_strain=-exx,
                                    lateral_stress=0.0, axial_strain_bulk=-eyy)

    # elastic-only: the first damage ends the elastic range
    damage = max(3, int(0.002 * scene.n_bonds)) if ELASTIC_ONLY else None
    return sample_loop(scene, lambda: advance(every), measure, damage_stop=damage)


finish(run, SERIES, SPECIMEN)
