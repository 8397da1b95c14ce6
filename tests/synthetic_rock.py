"""A synthetic rock for the calibration loop: micro -> macro with known laws (no YADE).

The laws have the paper's equation forms with other coefficients than the tables the Jacobian is seeded
from, a biaxial specimen weaker than the UCS one, a bond range that raises fc/sigma_t, and seed noise, so
the solver's secant updates have something to learn. tests/test_calibrate_solver.py tests the solver on it;
benchmarks/research/loop_scatter.py runs the loop on it many times with a profile's seed scatter.
"""

from __future__ import annotations

import math

import numpy as np

from slt_cli.calibrate.levers import GAMMA_SLOPES, auto_bond_range, to_x
from slt_cli.calibrate.loop import make_solver, run_loop
from slt_cli.calibrate.solver import Point

COEFS = {"a_U": 1.635, "b_U": 1.448, "c_U": 3.095, "d_U": 0.257, "e_U": 0.422, "f_U": 2.453, "g_U": 2.274,
         "h_U": 1.927, "b_s": 0.6644, "c_s": 0.1074, "d_s": 0.4247}
RR = 1 / 3


class Model:
    """micro -> macro with known laws (the 'truth'); ``calls`` counts evaluations."""

    def __init__(self, k_b=0.817, gamma=(1.2, 2.0, 1.0, -0.8, 1.8), scale=1.15, noise=0.0, biaxial_factor=0.95):
        # gamma: d ln(sigma_t, fc, E, nu, N_phi)/d bond range (the seeds are 1.45, 2.23, 1.15, -1.2, 2.0)
        self.k_b, self.g, self.scale, self.noise, self.bx = k_b, gamma, scale, noise, biaxial_factor
        self.calls = 0

    def fc(self, m):
        c, kk = COEFS, m["kk"]
        tens = m["sigma_cn"] * (1 - RR) * (c["a_U"] + c["b_U"] / (kk - 1)) * self.scale
        shear = m["tau_cs"] * RR * (c["c_U"] + c["d_U"] * (kk + 1)) * self.scale
        return min(tens, shear) * math.exp(self.g[1] * m.get("bond_range", 0.0))

    def macro(self, m, seed):
        c, kk, g = COEFS, m["kk"], m.get("bond_range", 0.0)
        wobble = 1 + self.noise * math.sin(7.3 * seed + 1.1)
        tan_phi = c["b_s"] * (1 - c["c_s"] / (m["mu"] + c["d_s"])) * 1.2
        n_phi = (math.sqrt(1 + tan_phi ** 2) + tan_phi) ** 2 * math.exp(self.g[4] * g)
        fc = self.fc(m) * wobble
        return {"sigma_t": m["sigma_cn"] * RR * self.k_b * math.exp(self.g[0] * g) * wobble,
                "fc": fc,
                "E": 2 * m["E_c"] * RR * (c["e_U"] + c["f_U"] / (kk + c["g_U"])) * 0.9 * math.exp(self.g[2] * g),
                "nu": (kk - 1) / (c["h_U"] * 1.1 * kk + 1) * math.exp(self.g[3] * g),
                "tx": lambda s3: self.bx * fc + s3 * n_phi}

    def lab(self, m, seed=7, confinings=(1e6, 6e6)):
        v = self.macro(m, seed)
        return {"sigma_t": v["sigma_t"], "fc": v["fc"], "E": v["E"], "nu": v["nu"],
                "triaxial": [{"confining": c, "peak": v["tx"](c)} for c in confinings]}


def evaluator(model, solver_box):
    def evaluate(name, micro, *, base, seeds, full):
        model.calls += 1
        vals = {}
        per = [model.macro(micro, s) for s in seeds]
        for t in solver_box[0].targets:
            if t.kind == "triaxial":
                if full:
                    vals[t.name] = float(np.mean([v["tx"](t.confining) for v in per]))
            else:
                vals[t.name] = float(np.mean([v[t.kind] for v in per]))
        per_seed = {s: {t.name: (v["tx"](t.confining) if t.kind == "triaxial" else v[t.kind])
                        for t in solver_box[0].targets if full or t.kind != "triaxial"}
                    for s, v in zip(seeds, per)}
        return Point(name, micro, to_x(micro, solver_box[0].levers), vals, base=base, seeds=tuple(seeds),
                     per_seed=per_seed)
    return evaluate


def start_for(lab):
    """The analytic start as verify builds it: eq. 19 kk, eq. 16 E_c, eqs. 11-13 candidates (tables' COEFS)."""
    c = COEFS
    kk = (1 + lab["nu"]) / (1 - c["h_U"] * lab["nu"])
    E_c = lab["E"] / (2 * RR * (c["e_U"] + c["f_U"] / (kk + c["g_U"])))
    s1 = lab["fc"] / ((1 - RR) * (c["a_U"] + c["b_U"] / (kk - 1)))
    t2 = lab["fc"] / (RR * (c["c_U"] + c["d_U"] * (kk + 1)))
    sb = lab["sigma_t"] / (RR * 0.817)
    base = {"rmin": 2e-4, "ratio": 2.0, "kk": kk, "E_c": E_c, "mu": 1.7}
    return [("set1", {**base, "sigma_cn": s1, "tau_cs": 2 * s1}), ("set2", {**base, "sigma_cn": t2, "tau_cs": t2}),
            ("brazilian", {**base, "sigma_cn": sb, "tau_cs": 2 * sb})]


def calibrate(model, lab, names=("E", "nu", "fc", "triaxial", "sigma_t"), tolerance=0.1, bond_range=0.0,
              seeds=(1, 2), max_iter=8, budget=30, profile=None):
    cands = start_for(lab)
    g = auto_bond_range(lab) if bond_range == "auto" else bond_range
    if g:  # as verify.candidates: shifted by the seeded slopes
        cands = [(n, {**m, "bond_range": g, "E_c": m["E_c"] * math.exp(-GAMMA_SLOPES["E"] * g),
                      **{k: m[k] * math.exp(-GAMMA_SLOPES["sigma_t" if n == "brazilian" else "fc"] * g)
                         for k in ("sigma_cn", "tau_cs")}}) for n, m in cands]
    solver = make_solver(lab, names, cands[0][1], COEFS, tolerance, bond_range=bond_range, profile=profile)
    box = [solver]
    n_tx = len(lab["triaxial"]) if "triaxial" in names else 0

    def cost(full, n_seeds):
        return n_seeds * (("sigma_t" in names) + 1 + (n_tx if full else 0))

    res = run_loop(solver, evaluator(model, box), cands, seeds=seeds, max_iter=max_iter, budget=budget, cost=cost)
    return solver, res


TRUTH = {"rmin": 2e-4, "ratio": 2.0, "sigma_cn": 40e6, "tau_cs": 80e6, "kk": 2.0, "E_c": 15e9, "mu": 1.0}


def sandstone_like():
    """A model whose fc/sigma_t is below the sandstone's lab values' 10.7, and those lab values."""
    # fc/sigma_t of the model is 3.5 at ratio 2 (tensile branch), below 4 at any ratio: the lab's 10.7 is out of
    # reach at gamma 0; gamma raises fc/sigma_t by exp(0.8 gamma) (at most 1.6x at gamma 0.6)
    model = Model(k_b=1.9, noise=0.0)
    lab = {"sigma_t": 5.99e6, "fc": 64e6, "E": 9.195e9, "nu": 0.226,
           "triaxial": [{"confining": 1e6, "peak": 0.95 * 64e6 + 3.0e6}, {"confining": 6e6, "peak": 0.95 * 64e6 + 18e6}]}
    return model, lab


class MeasuredRatioModel(Model):
    """YADE's CBM against the strength ratio as measured (tables/yade/reach/strength_ratio.csv at ``profile``):
    fc and sigma_t at a fixed sigma_cn follow the measured factors, so fc/sigma_t is flat below a ratio of
    ~1.25 and rises to its top at 2-2.5; the biaxial peaks' slope N_phi grows with the ratio (log-log 0.5, the
    triaxial probe) and mu moves it only below 1.7 and at low ratios.  Each run's values scatter by
    ``noise`` (a uniform draw from the set, seed and property: another set or seed, another draw)."""

    FC_TOP, SIGMA_T_TOP = 1.83, 0.351  # fc/sigma_cn and sigma_t/sigma_cn at the top, kk 3.5 (table 3's model, fast)

    def __init__(self, profile="fast", noise=0.0, salt=0):
        from slt_cli.calibrate.reach import ratio_relation
        super().__init__(noise=noise)
        self.rel, self.salt = ratio_relation(profile), salt

    def draw(self, m, seed, what):
        import hashlib
        key = repr((round(m["sigma_cn"]), round(m["tau_cs"]), round(m["kk"], 4), round(m["mu"], 4), seed, what)
                   + ((self.salt,) if self.salt else ()))
        u = int(hashlib.sha256(key.encode()).hexdigest()[:12], 16) / 16 ** 12
        return 1 + self.noise * math.sqrt(3) * (2 * u - 1)

    def macro(self, m, seed):
        c, kk, r = COEFS, m["kk"], m["tau_cs"] / m["sigma_cn"]
        fc = (m["sigma_cn"] * self.FC_TOP * math.exp(self.rel.ln("fc", r)) * (kk / 3.5) ** -0.2
              * self.draw(m, seed, "fc"))
        st = (m["sigma_cn"] * self.SIGMA_T_TOP * math.exp(self.rel.ln("sigma_t", r)) * (kk / 3.5) ** -0.17
              * self.draw(m, seed, "sigma_t"))
        shape = (c["e_U"] + c["f_U"] / (kk + c["g_U"])) / (c["e_U"] + c["f_U"] / (3.5 + c["g_U"]))
        mu_slope = 0.3 * min(1.0, max(0.0, math.log(3.0 / r) / math.log(3.0)))
        n = 4.3 * (r / 2) ** 0.5 * (min(m["mu"], 1.7) / 1.7) ** mu_slope
        bx = 0.9 * self.draw(m, seed, "tx")
        return {"sigma_t": st, "fc": fc, "E": m["E_c"] * 0.6036 * shape, "nu": (kk - 1) / (2.05 * kk + 1),
                "tx": lambda s3: bx * fc + s3 * n}
