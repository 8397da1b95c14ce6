"""Golden files of the five rendered test scripts (regenerate: SLT_UPDATE_GOLDEN=1 pytest this file).

The CBM include (_cbm.py.j2, owned and tested by the CBM helper) is cut out of the comparison and
replaced by one marker line, so editing it does not break these files; everything else a rendered
script holds (header, common block, the test's own engines and loop) is compared verbatim.
"""

import os
from pathlib import Path

import pytest

from slt_cli import paths
from slt_cli.engine import scenes, templates
from slt_cli.engine.kinds import KINDS

GOLDEN = Path(__file__).parent / "golden"
LOADING = {"tension": {}, "brazilian": {}, "ucs": {}, "shear": {"normal_stress": 5e6},
           "biaxial": {"confining": 1e6}}


def rendered(kind: str) -> str:
    spec = dict(scenes.test_spec(kind, profile="smoke", seed=1, loading=LOADING[kind]),
                packing_key="0123456789abcdef")
    ctx = scenes.context(spec, output="/slt-out/runs/fedcba9876543210/result.h5",
                         packing_path="/slt-out/packings/0123456789abcdef/packing.h5",
                         run_key="fedcba9876543210", template_hash="golden")
    text = templates.render(KINDS.template_for(spec), ctx)
    cbm = (paths.TEMPLATES / "_cbm.py.j2").read_text()
    cbm = templates.environment().from_string(cbm).render()  # as included (raw blocks resolved)
    assert cbm in text, "the CBM include is not pasted verbatim"
    return text.replace(cbm, "# <_cbm.py.j2 included here>\n")


@pytest.mark.parametrize("kind", KINDS.names)
def test_rendered_script_matches_golden(kind):
    path = GOLDEN / f"{kind}.py"
    text = rendered(kind)
    if os.environ.get("SLT_UPDATE_GOLDEN") == "1" or not path.exists():
        if not path.exists() and os.environ.get("SLT_UPDATE_GOLDEN") != "1":
            pytest.fail(f"{path} missing; run with SLT_UPDATE_GOLDEN=1 to create it")
        path.write_text(text)
    assert text == path.read_text(), f"{path} differs; check the diff, then SLT_UPDATE_GOLDEN=1"
