"""Real YADE: a three-run plan (plan F's form on one geometry) at the smoke profile, consolidated and
fitted into table 9's layout.  Budget: one shared packing and three smoke UCS runs, about 15 s here."""

from __future__ import annotations

import csv

import pytest

from slt_cli.engine.profile import YadeProfile
from slt_cli.plans import definitions, fit, results
from slt_cli.engine.executor import execute, make_executor

TINY_F = """plan: F
title: "UCS over E_c on one geometry (test)"
test: ucs
count: 3
paper: {text: "plan F's form, one geometry", count: 40}
fixed: {kk: 3.5}
blocks:
  - geometries: [[0.2, 1.67]]
    axes: {E_c_GPa: [5, 10, 20]}
"""


@pytest.mark.yade
@pytest.mark.timeout(300)
def test_tiny_plan_on_yade_then_fit_writes_table9(tmp_path):
    profile = YadeProfile.load()
    if profile.problems():
        pytest.fail("YADE is not usable here: " + "; ".join(profile.problems()))
    plans = tmp_path / "plans"
    plans.mkdir()
    (plans / "F.yaml").write_text(TINY_F)
    runs = definitions.expand_plan("F", profile="smoke", folder=plans)
    out = tmp_path / "out"
    with make_executor(2) as pool:
        outcomes = execute([(r.plan, r.spec) for r in runs], out, pool, profile=profile, timeout=240)
    assert all(o.result.ok for o in outcomes), [(o.result.status, o.result.reason) for o in outcomes]
    frame = results.consolidate("F", out, plans_folder=plans)
    assert (frame["status"] == "ok").all() and (frame["profile"] == "smoke").all()
    assert frame["E_GPa"].notna().all() and frame["fc_MPa"].gt(0).all()
    res = fit.fit_plan("F", frame)
    assert len(res.cells) == 1, res.notes
    k_e = res.cells[0]
    # one packing at three contact moduli: in a linear CBM E scales with E_c and R^2 would be 1; the
    # smoke engine gave E/(E_c RR) = 1.78, 1.71, 1.39 at 5, 10, 20 GPa (R^2 0.94, K_E 1.47 where
    # table 9 has 1.51), so the bound is loose: K_E's accuracy is the engine's business
    assert k_e.r2 > 0.8 and 0.5 < k_e.value < 3.0 and k_e.n_runs == 3
    written = fit.write_tables([res], tmp_path / "yade")
    assert written == {"table09.csv": 1}
    row = next(csv.DictReader(open(tmp_path / "yade" / "table09.csv")))
    assert row["coefficient"] == "K_E" and row["rmin_mm"] == "0.2" and row["n_runs"] == "3"
    print(f"YADE smoke: K_E = {k_e.value:.3f}, R2 = {k_e.r2:.4f}, E (GPa) = {list(frame['E_GPa'])}")
