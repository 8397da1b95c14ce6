"""Real YADE: `slt calibrate` on the paper's sandstone at the smoke profile, one iteration, no triaxial, one seed.
Budget: 2 packings + 8 smoke runs (Brazilian and UCS of 3 candidates and 1 iteration), ~40 s on 2 cores."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from slt_cli.cli import cli
from slt_cli.paths import EXAMPLES

from yade_helpers import yade_or_skip


@pytest.mark.yade
@pytest.mark.timeout(400)
def test_sandstone_smoke_calibration_on_yade(tmp_path):
    yade_or_skip()
    text = (EXAMPLES / "sandstone.yaml").read_text()
    text = text[:text.index("  triaxial:")] + text[text.index("particles:"):]  # no biaxial runs here
    f = tmp_path / "sandstone.yaml"
    f.write_text(text)
    args = ["calibrate", str(f), "--profile", "smoke", "--max-iter", "1", "--seeds", "1", "--bond-range", "0",
            "--out", str(tmp_path / "out"), "--timeout", "240", "--json"]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["status"] == "ok" and doc["counts"]["failed"] == 0
    assert [t["name"] for t in doc["trials"]][:3] == ["set1", "set2", "brazilian"]
    assert doc["counts"]["runs"] == 8
    for t in doc["trials"]:
        for q in ("sigma_t", "fc", "E", "nu"):
            assert math.isfinite(t["simulated"][q]) and t["simulated"][q] > 0, (t["name"], q)
    # E is elastic: eq. 16's E_c gives the lab's E within 25 % on every candidate (same kk and E_c)
    for t in doc["trials"][:3]:
        assert abs(t["errors"]["E"]) < 0.25, t["errors"]
    assert doc["final"] is not None and (tmp_path / "out/calibrate/sandstone/smoke/report.md").exists()
    assert doc["versions"]["yade"] and set(doc["targets"]) == {"E", "nu", "fc", "sigma_t"}
    again = json.loads(CliRunner().invoke(cli, args).stdout)
    assert again["counts"]["launched"] == 0 and again["final"] == doc["final"]
