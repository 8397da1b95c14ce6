"""The one policy of tests/golden: a rendered script verbatim, except the CBM include.

Every golden file (the five test scripts, packing.py, two_disk.py, ucs_moments.py: the UCS with
moment-carrying bonds) holds the rendered script with the rendered CBM include (_cbm.py.j2 and the
_cbm_state.py.j2 it pastes) cut out and replaced by one marker line; cbm_moments.diff holds the lines
the moment lever adds to the CBM include (the part of ucs_moments.py the cut leaves out). Why: the include is the same text in all seven scripts and has its own checks
(the two-disk cases, the shear-break test, the template hash of every run); everything else a
script holds (header, context values, _common, _h5, _pressure and the test's own part) is compared
to the letter. Regenerate deliberately with SLT_UPDATE_GOLDEN=1 and read the diff.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from slt_cli.engine import templates

GOLDEN = Path(__file__).parent / "golden"
MARKER = "# <_cbm.py.j2 included here>\n"


def cut_cbm(text: str, thickness: float, **moments) -> str:
    """text with its CBM include (rendered with this thickness and the moment lever's values, as the
    script's context gave them) cut."""
    cbm = templates.render("_cbm.py.j2", {"thickness": thickness, **moments})
    assert text.count(cbm) == 1, "the CBM include is not pasted verbatim, once"
    return text.replace(cbm, MARKER)


def check(name: str, text: str) -> None:
    """Compare text with tests/golden/<name>; SLT_UPDATE_GOLDEN=1 writes it instead."""
    path = GOLDEN / name
    if os.environ.get("SLT_UPDATE_GOLDEN") == "1":
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    elif not path.exists():
        pytest.fail(f"golden file {path} missing; create it with SLT_UPDATE_GOLDEN=1")
    assert text == path.read_text(), f"{path} differs; check the diff, then SLT_UPDATE_GOLDEN=1"
