"""Shared by the real-YADE tests: skip without YADE, run one test spec (the session's output folder is
tests/conftest.py's ``shared_out`` fixture)."""

import math

import pytest

from slt_cli.engine import runner, scenes
from slt_cli.engine.parse import macro_properties
from slt_cli.engine.profile import YadeProfile


def yade_or_skip() -> YadeProfile:
    profile = YadeProfile.load()
    problems = profile.problems()
    if problems:
        pytest.skip("YADE not usable: " + problems[0])
    return profile


def run_test(out, kind, profile="smoke", timeout=300, **kw):
    """Run one test spec through the real runner; returns (RunResult, macro properties)."""
    spec = scenes.test_spec(kind, profile=profile, **kw)
    result = runner.run_one(spec, out, profile=yade_or_skip(), timeout=timeout)
    assert result.status in ("ok", "failed"), f"{kind}: {result.status}: {result.reason} (log {result.log})"
    if not result.path.exists():  # the packing failed: no result file, the reason is the runner's
        return result, {"status": result.status, "reason": result.reason}
    return result, macro_properties(result.path)


def rr(micro):
    return 1.0 / (1.0 + micro["ratio"])


def fc_table7(sigma_cn, tau_cs):
    """Table 7 (plan C) fit of fc = a sigma_cn + b tau_cs, by strength-ratio bin."""
    ratio = tau_cs / sigma_cn
    bins = [(0.428, 0.0398, 1.7570), (0.714, 0.1392, 1.4726), (1.2, 0.694, 0.694), (2.0, 1.591, -0.0740),
            (5.0, 1.549, -0.0318), (math.inf, 1.419, -0.0010)]
    for top, a, b in bins:
        if ratio <= top:
            return a * sigma_cn + b * tau_cs
    raise AssertionError


def packing_context(pspec: dict, output: str) -> dict:
    """The context the runner renders packing.py.j2 with, for a packing spec (output: packing.h5)."""
    from slt_cli.engine.identity import plan_packing
    from slt_cli.engine.scenes import SCENES

    planned = plan_packing(pspec)
    return SCENES.context(pspec, output=str(output), packing_path=None, run_key=planned.key,
                          template_hash=planned.template_hash)
