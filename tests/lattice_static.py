"""Static linear solution of a finite bonded disk lattice under frictionless platens (test truth).

Each bond: normal spring kn along the branch, shear spring ks on the contact's tangential displacement
(translations and both disks' spins, lever R); each top/bottom-row disk: a platen spring kw along y.
The platens are displaced by -D (top) and +D (bottom); K u = f is solved with scipy. Returned: the
platen stress (force / specimen width), the platen strain, and the least-squares homogeneous strain of
all disks, i.e. what the UCS template measures (E, E_bulk, nu), for the specimen exactly as laid.
"""

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.spatial import cKDTree


def solve_ucs(x, y, r, kn, ks, kw, tol=1e-6):
    x, y, r = (np.asarray(v, dtype=float) for v in (x, y, r))
    n = len(x)
    pairs = np.array(sorted(cKDTree(np.c_[x, y]).query_pairs(2 * r.max() * (1 + tol))))
    pairs = pairs[np.hypot(x[pairs[:, 1]] - x[pairs[:, 0]], y[pairs[:, 1]] - y[pairs[:, 0]])
                  <= (r[pairs[:, 0]] + r[pairs[:, 1]]) * (1 + tol)]
    rows, cols, vals = [], [], []
    for a, b in pairs:
        d = np.array([x[b] - x[a], y[b] - y[a]])
        nn = d / np.linalg.norm(d)
        t = np.array([-nn[1], nn[0]])
        gn = np.array([-nn[0], -nn[1], 0.0, nn[0], nn[1], 0.0])
        gt = np.array([-t[0], -t[1], -r[a], t[0], t[1], -r[b]])
        dofs = np.array([3 * a, 3 * a + 1, 3 * a + 2, 3 * b, 3 * b + 1, 3 * b + 2])
        local = kn * np.outer(gn, gn) + ks * np.outer(gt, gt)
        rows.extend(np.repeat(dofs, 6))
        cols.extend(np.tile(dofs, 6))
        vals.extend(local.ravel())
    top = np.where(np.isclose(y + r, (y + r).max()))[0]
    bot = np.where(np.isclose(y - r, (y - r).min()))[0]
    f = np.zeros(3 * n)
    disp = 1e-6
    for ids, w in ((top, -disp), (bot, disp)):
        rows.extend(3 * ids + 1)
        cols.extend(3 * ids + 1)
        vals.extend([kw] * len(ids))
        f[3 * ids + 1] += kw * w
    rows.append(0)   # a soft pin of one x: no rigid translation along x
    cols.append(0)
    vals.append(1e-6 * kn)
    K = sp.csr_matrix((vals, (rows, cols)), shape=(3 * n, 3 * n))
    u = sla.spsolve(K, f)
    ux, uy = u[0::3], u[1::3]
    force = float(np.sum(kw * (uy[top] + disp)))      # disks push the top platen up
    width = float((x + r).max() - (x - r).min())
    height = float((y + r).max() - (y - r).min())
    stress = force / width
    a = np.column_stack([x, y, np.ones(n)])
    exx = np.linalg.lstsq(a, ux, rcond=None)[0][0]
    eyy = np.linalg.lstsq(a, uy, rcond=None)[0][1]
    return {"E": stress / (2 * disp / height), "E_bulk": stress / -eyy, "nu": exx / -eyy,
            "n_bonds": len(pairs)}
