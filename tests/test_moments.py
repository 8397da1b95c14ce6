"""Moment-carrying bonds (micro rolling_stiffness, rolling_friction): in the spec and the key only when
used, every script byte for byte today's without them, the CBM include's blocks with them, `slt run`'s
options and the exports. Real YADE's two-disk check: tests/test_cbm_moments_yade.py."""

from __future__ import annotations

import difflib

import pytest

from golden_files import check, cut_cbm
from slt_cli.commands.run import build_spec
from slt_cli.engine import runner, scenes, templates
from slt_cli.engine.kinds import KINDS
from slt_cli.equations import THICKNESS
from slt_cli.errors import InputError

LEVER = {"rolling_stiffness": 1.0, "rolling_friction": 0.5}
OFF = {"rolling_stiffness": 0.0, "rolling_friction": 0.0}


def _rendered(kind, micro=None, **cbm):
    spec = dict(scenes.test_spec(kind, micro, profile="smoke", seed=1), packing_key="0123456789abcdef")
    ctx = scenes.context(spec, output="/slt-out/runs/fedcba9876543210/result.h5",
                         packing_path="/slt-out/packings/0123456789abcdef/packing.h5",
                         run_key="fedcba9876543210", template_hash="golden")
    return templates.render(scenes.SCENES.template_for(spec), ctx), ctx


def test_absent_or_zero_the_lever_leaves_spec_and_key_as_they_were():
    plain = scenes.test_spec("ucs", profile="smoke")
    assert "rolling_stiffness" not in plain["micro"] and "rolling_friction" not in plain["micro"]
    assert scenes.test_spec("ucs", OFF, profile="smoke") == plain
    assert runner.plan_run(scenes.test_spec("ucs", OFF, profile="smoke")).key == runner.plan_run(plain).key
    on = scenes.test_spec("ucs", LEVER, profile="smoke")
    assert {k: on["micro"][k] for k in LEVER} == LEVER
    assert runner.plan_run(on).key != runner.plan_run(plain).key
    only_stiffness = scenes.test_spec("ucs", {"rolling_stiffness": 2.0}, profile="smoke")["micro"]
    assert only_stiffness["rolling_stiffness"] == 2.0 and "rolling_friction" not in only_stiffness
    assert scenes.micro_values(plain["micro"])["rolling_stiffness"] == 0.0


@pytest.mark.parametrize("micro, match", [
    ({"rolling_stiffness": -1.0}, "micro.rolling_stiffness must be within"),
    ({"rolling_stiffness": float("nan")}, "micro.rolling_stiffness must be within"),
    ({"rolling_stiffness": 1e3}, "micro.rolling_stiffness must be within"),
    ({"rolling_stiffness": 1.0, "rolling_friction": -0.1}, "micro.rolling_friction must be within"),
    ({"rolling_friction": 0.5}, "micro.rolling_friction 0.5 needs a rolling_stiffness > 0"),
])
def test_bad_lever_values_name_the_field(micro, match):
    with pytest.raises(InputError, match=match):
        scenes.test_spec("ucs", micro, profile="smoke")


@pytest.mark.parametrize("kind", KINDS.names)
def test_without_the_lever_every_script_is_todays_to_the_byte(kind):
    plain, ctx = _rendered(kind)
    assert _rendered(kind, OFF)[0] == plain
    assert "ALPHA_KR" not in plain and "momentRotationLaw, mat.alphaKr" not in plain
    assert ctx["rolling_stiffness"] == 0.0 and ctx["rolling_friction"] == 0.0


def test_with_the_lever_every_script_holds_the_cbm_blocks_and_stays_python():
    for kind in KINDS.names:
        text, _ = _rendered(kind, LEVER)
        compile(text, kind, "exec")
        assert "\nALPHA_KR = 1.0\nETA_ROLL = 0.5\n" in text
        assert "CBM[\"law2coh\"].always_use_moment_law = True" in text


def test_golden_ucs_script_with_the_lever():
    """The policy of tests/golden: the script verbatim, its CBM include (rendered with the lever) cut."""
    text, ctx = _rendered("ucs", LEVER)
    check("ucs_moments.py", cut_cbm(text, ctx["thickness"], **LEVER))


def test_golden_lines_the_lever_adds_to_the_cbm_include():
    """What the cut leaves out of ucs_moments.py: the CBM include's lines the lever adds, as a diff."""
    plain = templates.render("_cbm.py.j2", {"thickness": THICKNESS})
    moments = templates.render("_cbm.py.j2", {"thickness": THICKNESS, **LEVER})
    diff = difflib.unified_diff(plain.splitlines(True), moments.splitlines(True), "_cbm.py.j2 (plain)",
                                "_cbm.py.j2 (rolling_stiffness 1, rolling_friction 0.5)", n=1)
    text = "".join(diff)
    assert all(not line.startswith("-") or line.startswith("---") for line in text.splitlines())  # adds only
    check("cbm_moments.diff", text)


def test_slt_run_takes_the_lever():
    spec = build_spec("ucs", "smoke", 1, {"rolling_stiffness": "2", "rolling_friction": "1"})
    assert spec["micro"]["rolling_stiffness"] == 2.0 and spec["micro"]["rolling_friction"] == 1.0
    with pytest.raises(InputError, match="--rolling-stiffness: implausibly large"):
        build_spec("ucs", "smoke", 1, {"rolling_stiffness": "1000"})
    with pytest.raises(InputError, match="--rolling-friction: must be >= 0"):
        build_spec("ucs", "smoke", 1, {"rolling_stiffness": "1", "rolling_friction": "-1"})
    with pytest.raises(InputError, match="^--rolling-friction: 0.5 needs a rolling_stiffness > 0"):
        build_spec("ucs", "smoke", 1, {"rolling_friction": "0.5"})
