"""Synthetic plan results with known coefficients: what `slt fit` must give back.

The model is formulas.SYNTHETIC (the paper's equation forms with coefficients smooth in the geometry,
``formulas.coefficients``); this module shapes its responses as ``results.consolidate`` writes them.
"""

from __future__ import annotations

from fake_yade import formulas
from fake_yade.formulas import SWITCH, coefficients  # noqa: F401 (the synthetic truth)
from slt_cli import equations as eq

MODEL = formulas.SYNTHETIC
ucs, young = MODEL.ucs, MODEL.young


def macro(spec: dict, noise: float = 0.0, tension_form: str = "eq9") -> dict:
    return MODEL.macro(spec, noise=noise, tension_form=tension_form)


def bin_truth(table: str, lo: float, hi: float, rmin_mm: float = 0.2, ratio: float = 1.67) -> dict:
    """The exact (a, b) of table 7 (fc = a sigma_cn + b tau_cs) or 12 (c = a sigma_cn + b tau_cs)
    in a strength-ratio bin at the plan-C/G geometry (kk 3.5); a one-point bin [1, 1] gives a + b."""
    RR, c = eq.rr(ratio), coefficients(rmin_mm, ratio)
    if table == "table07":
        shear_b, tensile_a = RR * eq.eq13_k(3.5, c["c_U"], c["d_U"]), (1 - RR) * eq.eq12_k(3.5, c["a_U"], c["b_U"])
    else:
        shear_b, tensile_a = eq.eq25_shear(1.0, RR, c["a_s"]), eq.eq25_tensile(1.0, ratio, c["a_n"])
    if hi <= SWITCH:
        return {"a": 0.0, "b": shear_b, "a_plus_b": shear_b}
    if lo > SWITCH:
        return {"a": tensile_a, "b": 0.0, "a_plus_b": tensile_a}
    raise ValueError(f"bin {lo}-{hi} straddles the synthetic switch at {SWITCH}")


def results_frame(plan_spec: str, noise: float = 0.01, profile: str = "fast", seed: int = 1,
                  tension_form: str = "eq9", fail_every: int = 0):
    """A results table shaped as ``results.consolidate`` writes it, for the runs SPEC names, filled
    from the model.  ``fail_every = k`` marks every k-th run failed (no macro values)."""
    import pandas as pd

    from slt_cli.plans import definitions, results

    rows = []
    for i, run in enumerate(definitions.expand(plan_spec, profile=profile, seed=seed)):
        if fail_every and i % fail_every == fail_every - 1:
            props = {"status": "failed", "reason": "synthetic failure"}
        else:
            props = {"status": "ok", "reason": "", "steps": 1000, "wall_time": 1.0,
                     "coordination": 4.2, "n_disks": 1000, **macro(run.spec, noise, tension_form)}
        rows.append(results.row(run, props, key=f"synthetic-{run.plan}-{run.index:03d}"))
    return pd.DataFrame(rows, columns=results.COLUMNS)
