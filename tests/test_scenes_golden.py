"""Golden files of the five rendered test scripts (regenerate: SLT_UPDATE_GOLDEN=1 pytest this file).

The policy (tests/golden_files.py, the same for every golden file): the rendered script verbatim,
the CBM include cut out and replaced by one marker line.
"""

import pytest

from golden_files import check, cut_cbm
from slt_cli.engine import scenes, templates
from slt_cli.engine.kinds import KINDS

LOADING = {"tension": {}, "brazilian": {}, "ucs": {}, "shear": {"normal_stress": 5e6},
           "biaxial": {"confining": 1e6}}


def rendered(kind: str) -> str:
    spec = dict(scenes.test_spec(kind, profile="smoke", seed=1, loading=LOADING[kind]),
                packing_key="0123456789abcdef")
    ctx = scenes.context(spec, output="/slt-out/runs/fedcba9876543210/result.h5",
                         packing_path="/slt-out/packings/0123456789abcdef/packing.h5",
                         run_key="fedcba9876543210", template_hash="golden")
    return cut_cbm(templates.render(scenes.SCENES.template_for(spec), ctx), ctx["thickness"])


@pytest.mark.parametrize("kind", KINDS.names)
def test_rendered_script_matches_golden(kind):
    check(f"{kind}.py", rendered(kind))
