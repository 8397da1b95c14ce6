"""The paper's sensitivity study (section 2.1, fig. 8): a Plackett-Burman screening of the micro-parameters.

A 12-run Plackett-Burman design (pyDOE3's ``pbdesign``) takes up to 11 two-level factors; the factors are
the micro-parameters below, the unused columns are dummies that estimate the error.  Each design row is
simulated as a Brazilian test (sigma_t), a UCS test (fc, E, nu) and direct shear at three normal
stresses (c and phi from the Mohr-Coulomb line), through the runner plan runs use, so a study resumes
and shares finished runs with run-plan (same keys).

Effects are the main-effect regression on coded levels (-1, +1): the effect of a factor is
mean(y | high) - mean(y | low), its standardized effect the t value coefficient / SE with the residual
degrees of freedom of the 12 runs (12 - 1 - number of factors), and the alpha = 0.05 reference line is
the two-sided t quantile, as in Minitab's Pareto chart of standardized effects the paper shows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import definitions

STUDY = "PB"  # the plan label of the study's runs in the runner's records


@dataclass(frozen=True)
class Factor:
    name: str        # a plan parameter (definitions.PARAMETERS), in its unit
    label: str       # as the chart shows it
    low: float
    high: float
    why: str = ""


# Low and high levels: inside the ranges the paper's plans span (section 2.2, table 3's constants in
# between), away from what the smoke profile cannot build (Rmax/Rmin = 1 does not jam at porosity 0.16).
FACTORS = (
    Factor("rmin_mm", "Rmin", 0.15, 0.3, "mm; plans A/B/D span 0.1-0.5, table 3 holds 0.2"),
    Factor("ratio", "Rmax/Rmin", 1.67, 3.0, "plans span 1.2-8, table 3 holds 1.67"),
    Factor("kk", "kn/ks", 2.0, 5.0, "plan D spans 1.5-11, table 3 holds 3.5"),
    Factor("E_c_GPa", "E_c", 5.0, 15.0, "GPa; plan F spans 1-20, table 3 holds 10"),
    Factor("sigma_cn_MPa", "sigma_cn", 10.0, 30.0, "MPa; plans C/G span 5-70, table 3 holds 20"),
    Factor("tau_cs_MPa", "tau_cs", 20.0, 60.0, "MPa; plans C/G span 5-70, table 3 holds 20/50"),
    Factor("mu", "mu", 0.5, 2.5, "plans E/H span 0.1-10, table 3 holds 1.7"),
)
NORMAL_STRESSES_MPA = (2.0, 6.0, 10.0)  # direct shear, as plans H and I
RESPONSES = {  # response -> (test, unit)
    "sigma_t": ("brazilian", "MPa"), "fc": ("ucs", "MPa"), "E": ("ucs", "GPa"), "nu": ("ucs", ""),
    "c": ("shear", "MPa"), "phi": ("shear", "deg"),
}
ALPHA = 0.05


def design(n_factors: int) -> np.ndarray:
    """The 12-run Plackett-Burman matrix (rows: runs, columns: 11 coded factors -1/+1)."""
    if not 1 <= n_factors <= 11:
        raise ValueError(f"a 12-run Plackett-Burman design takes 1-11 factors, got {n_factors}")
    from pyDOE3 import pbdesign

    matrix = np.asarray(pbdesign(11), dtype=float)
    if matrix.shape != (12, 11):  # pyDOE3 sizes the design to the factors: 11 -> 12 runs
        raise RuntimeError(f"pyDOE3.pbdesign(11) gave a {matrix.shape} design, expected (12, 11)")
    return matrix


def levels(factors=FACTORS) -> list[dict]:
    """Each design row as plan parameters (plan units), factor columns first, dummies dropped."""
    coded = design(len(factors))[:, :len(factors)]
    return [{f.name: (f.high if x > 0 else f.low) for f, x in zip(factors, row)} for row in coded]


def runs(profile: str = "smoke", seed: int = 1, factors=FACTORS) -> list[definitions.PlanRun]:
    """The study's simulations: per design row a Brazilian, a UCS and a shear box per normal stress."""
    out: list[definitions.PlanRun] = []
    for row, params in enumerate(levels(factors)):
        tests = [("brazilian", {}), ("ucs", {})] + [("shear", {"normal_stress_MPa": s})
                                                      for s in NORMAL_STRESSES_MPA]
        for test, extra in tests:
            p = {**params, **extra}
            ordered = {k: p[k] for k in definitions.KNOWN if k in p}
            spec = definitions.spec_of(test, ordered, profile, seed)
            out.append(definitions.PlanRun(STUDY, len(out), spec, dict(ordered, design_row=row)))
    return out


def responses(frame) -> tuple[dict[str, list[float]], list[str]]:
    """Per response its 12 values (design-row order; NaN where a run did not finish ok), and notes."""
    from ..equations import mohr_coulomb

    n = int(frame["design_row"].max()) + 1 if len(frame) else 0
    out = {name: [math.nan] * n for name in RESPONSES}
    notes: list[str] = []
    ok = frame[frame["status"] == "ok"]
    for row in range(n):
        g = ok[ok["design_row"] == row]
        bz, ucs, sh = (g[g["kind"] == k] for k in ("brazilian", "ucs", "shear"))
        if len(bz):
            out["sigma_t"][row] = float(bz["sigma_t_MPa"].iloc[0])
        if len(ucs):
            out["fc"][row], out["E"][row], out["nu"][row] = (float(ucs[c].iloc[0])
                                                            for c in ("fc_MPa", "E_GPa", "nu"))
        sh = sh[np.isfinite(sh["tau_peak_MPa"].astype(float))]
        if len(sh) >= 2:
            c, tanphi, _ = mohr_coulomb(sh["normal_stress_MPa"], sh["tau_peak_MPa"])
            out["c"][row], out["phi"][row] = c, math.degrees(math.atan(tanphi))
        elif len(g):
            notes.append(f"design row {row}: {len(sh)} shear run(s) ok, c and phi need 2")
    return out, notes


def effects(y, factors=FACTORS, alpha: float = ALPHA) -> dict:
    """Main effects of one response over the design: effect, coefficient, t (standardized), p, and the
    reference |t| at ``alpha``; None where a design row has no value (the design is then unbalanced)."""
    from scipy import stats

    y = np.asarray(y, float)
    k = len(factors)
    X = design(k)[:, :k]
    if len(y) != len(X) or not np.all(np.isfinite(y)):
        return {"complete": False, "missing_rows": [i for i, v in enumerate(y) if not math.isfinite(v)]}
    A = np.column_stack([np.ones(len(y)), X])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    dof = len(y) - A.shape[1]
    mse = float(resid @ resid) / dof
    se = math.sqrt(mse / len(y))  # orthogonal +-1 columns: var(coef) = mse / N
    # a response the factors explain exactly (no error left): t is huge, not infinite, so JSON stays JSON
    se = max(se, 1e-12 * max(float(np.abs(coef[1:]).max()), 1e-300))
    t_ref = float(stats.t.ppf(1 - alpha / 2, dof))
    rows = []
    for f, b in zip(factors, coef[1:]):
        t = float(b / se)
        rows.append({"factor": f.name, "label": f.label, "effect": float(2 * b), "coefficient": float(b),
                     "t": t, "p": float(2 * stats.t.sf(abs(t), dof)), "significant": bool(abs(t) > t_ref)})
    return {"complete": True, "mean": float(coef[0]), "dof": dof, "t_ref": t_ref, "alpha": alpha,
            "effects": sorted(rows, key=lambda r: -abs(r["t"]))}


def collect(study_runs: list[definitions.PlanRun], out_dir, template_root=None, kinds=None):
    """The study's results table (results.row per run, plus its design row), from the runner's files."""
    import pandas as pd

    from ..engine import identity
    from ..engine.scenes import SCENES
    from . import results

    rows = []
    for run in study_runs:
        path = identity.plan_run(run.spec, template_root, kinds or SCENES).result_path(out_dir)
        props = results._props(path) if path.exists() else {"status": results.MISSING,
                                                             "reason": "no result.h5 yet"}
        rows.append(dict(results.row(run, props, key=path.parent.name), design_row=run.params["design_row"]))
    return pd.DataFrame(rows)


def analyse(frame, factors=FACTORS) -> dict:
    """Per response its 12 values and effects; what could not be computed, said in notes."""
    values, notes = responses(frame)
    doc = {"factors": factor_table(factors), "alpha": ALPHA, "responses": {}, "notes": notes}
    for name, y in values.items():
        test, unit = RESPONSES[name]
        doc["responses"][name] = {"test": test, "unit": unit, "values": [None if math.isnan(v) else v for v in y],
                                  **effects(y, factors)}
    return doc


def factor_table(factors=FACTORS) -> list[dict]:
    return [{"name": f.name, "label": f.label, "low": f.low, "high": f.high, "note": f.why} for f in factors]


def pareto_chart(doc: dict, path) -> "object":
    """The Pareto charts of standardized effects (fig. 8's layout): one panel per response, |t| bars
    sorted, the alpha reference line dashed.  Returns the PNG's path (None if no response is complete)."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [(n, r) for n, r in doc["responses"].items() if r.get("complete")]
    if not done:
        return None
    fig, axes = plt.subplots(2, 3, figsize=(12, 7))
    for ax, (name, r) in zip(axes.flat, done):
        eff = r["effects"][::-1]  # largest on top
        t = [abs(e["t"]) for e in eff]
        ax.barh([e["label"] for e in eff], t, color=["C3" if e["significant"] else "C0" for e in eff])
        ax.axvline(r["t_ref"], ls="--", color="k", lw=1)
        ax.set_title(f"{name} ({r['test']})", fontsize=11)
        ax.set_xlabel(f"|standardized effect| t (-), ref. {r['t_ref']:.3g} (α {r['alpha']:g})", fontsize=10)
        ax.tick_params(labelsize=10)
    for ax in list(axes.flat)[len(done):]:
        ax.axis("off")
    # which runs made it: a smoke screening is not a fast one
    fig.suptitle(f"Plackett-Burman screening, profile {doc.get('profile', '?')}, seed {doc.get('seed', '?')}",
                 fontsize=12)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def design_frame(factors=FACTORS):
    """The design as a table: coded columns and the levels each row runs at."""
    import pandas as pd

    coded = design(len(factors))
    frame = pd.DataFrame(coded[:, :len(factors)].astype(int), columns=[f"{f.name}_coded" for f in factors])
    for j in range(len(factors), coded.shape[1]):
        frame[f"dummy{j - len(factors) + 1}_coded"] = coded[:, j].astype(int)
    for f, col in zip(factors, pd.DataFrame(levels(factors)).items()):
        frame[f.name] = col[1].to_numpy()
    frame.insert(0, "design_row", range(len(frame)))
    return frame
