"""`slt run TEST` with the run swapped for a canned result (no YADE): options, units, output, errors."""

import json
from types import SimpleNamespace

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from slt_cli.cli import cli
from slt_cli.commands import run as run_cmd


def canned(path, kind, status="ok", reason=""):
    eps = np.linspace(0, 0.01, 101)
    sig = np.minimum(5e9 * eps, 29e6)
    sig[80:] = 15e6
    with h5py.File(path, "w") as f:
        f.attrs.update(status=status, reason=reason, kind=kind, spec=json.dumps({"loading": {"normal_stress": 2e6}}),
                       steps=1000, wall_time=2.0)
        g = f.create_group("series")
        for k, v in {"axial_strain": eps, "axial_stress": sig, "lateral_strain": -0.25 * eps,
                     "axial_strain_bulk": eps, "shear_stress": sig, "normal_stress": 0 * eps + 2e6}.items():
            g.create_dataset(k, data=v)
        f.create_group("specimen").attrs.update(n_disks=374, n_bonds=748, coordination=4.0)
    return path


@pytest.fixture
def fake_run(monkeypatch, tmp_path):
    calls = []

    def execute(spec, out, timeout, status="ok", reason=""):
        calls.append((spec, out, timeout))
        path = canned(tmp_path / f"{spec['kind']}.h5", spec["kind"], fake_run.status, fake_run.reason)
        st = "ok" if fake_run.runner_status is None else fake_run.runner_status
        return SimpleNamespace(status=st, reason=fake_run.runner_reason, key="k123", path=path,
                               cached=False, log=tmp_path / "log.txt")

    fake_run = SimpleNamespace(calls=calls, status="ok", reason="", runner_status=None, runner_reason="")
    monkeypatch.setattr(run_cmd, "execute", execute)
    return fake_run


def test_units_reach_the_spec_in_si(fake_run):
    r = CliRunner().invoke(cli, ["run", "ucs", "--rmin", "0.25mm", "--sigma-cn", "30MPa", "--tau-cs", "60",
                                 "--ec", "12GPa", "--kk", "2.5", "--ratio", "2", "--mu", "0.9",
                                 "--porosity", "0.15", "--profile", "smoke", "--seed", "3", "--timeout", "50"])
    assert r.exit_code == 0, r.output
    spec, out, timeout = fake_run.calls[0]
    m = spec["micro"]
    assert m["rmin"] == pytest.approx(2.5e-4) and m["sigma_cn"] == pytest.approx(3e7)
    assert m["tau_cs"] == pytest.approx(6e7)  # a plain number is in MPa
    assert m["E_c"] == pytest.approx(1.2e10) and (m["kk"], m["ratio"], m["mu"], m["porosity"]) == (2.5, 2, 0.9, 0.15)
    assert spec["profile"] == "smoke" and spec["seed"] == 3 and timeout == 50 and out == "slt-out"


def test_human_output_in_mpa_and_gpa(fake_run):
    r = CliRunner().invoke(cli, ["run", "ucs", "--profile", "smoke"])
    assert r.exit_code == 0, r.output
    assert "fc 29 MPa" in r.output and "E 5 GPa" in r.output and "nu 0.250" in r.output
    assert "374 disks" in r.output and "coordination 4.00" in r.output and "result: " in r.output


def test_elastic_only_fc_is_printed_as_a_lower_bound(fake_run, monkeypatch):
    from slt_cli.engine import parse
    real = parse.macro_properties
    monkeypatch.setattr(parse, "macro_properties", lambda p: {**real(p), "fc_is_lower_bound": True})
    r = CliRunner().invoke(cli, ["run", "ucs", "--elastic-only"])
    assert r.exit_code == 0, r.output
    assert fake_run.calls[0][0]["loading"]["elastic_only"] == 1.0
    assert "fc >= 29 MPa (lower bound" in r.output


def test_json_output_is_si_and_names_the_file(fake_run):
    r = CliRunner().invoke(cli, ["run", "ucs", "--json"])
    d = json.loads(r.output)
    assert d["fc"] == pytest.approx(29e6) and d["E"] == pytest.approx(5e9) and d["nu"] == pytest.approx(0.25)
    assert d["path"].endswith("ucs.h5") and d["status"] == "ok"


def test_shear_takes_its_normal_stress(fake_run):
    r = CliRunner().invoke(cli, ["run", "shear", "--normal-stress", "2MPa", "--json"])
    assert r.exit_code == 0, r.output
    assert fake_run.calls[0][0]["loading"]["normal_stress"] == 2e6
    assert json.loads(r.output)["tau_peak"] == pytest.approx(29e6)
    r = CliRunner().invoke(cli, ["run", "biaxial", "--confining", "6 MPa", "--json"])
    assert fake_run.calls[1][0]["loading"]["confining"] == 6e6


def test_failed_run_is_one_line_and_exit_4(fake_run):
    fake_run.status, fake_run.reason = "failed", "diverged: NaN position of disk 3 at step 10"
    r = CliRunner().invoke(cli, ["run", "ucs"])
    assert r.exit_code == 4
    assert "NaN position of disk 3" in r.output and len(r.output.strip().splitlines()) == 1


def test_runner_failure_is_exit_4(fake_run):
    fake_run.runner_status, fake_run.runner_reason = "timeout", "no result after 5 s (timeout); killed"
    r = CliRunner().invoke(cli, ["run", "tension", "--timeout", "5"])
    assert r.exit_code == 4 and "timeout" in r.output and len(r.output.strip().splitlines()) == 1


def test_bad_unit_is_an_input_error(fake_run):
    r = CliRunner().invoke(cli, ["run", "ucs", "--sigma-cn", "20 mm"])
    assert r.exit_code == 2 and "--sigma-cn" in r.output
    r = CliRunner().invoke(cli, ["run", "ucs", "--ratio", "0.5"])
    assert r.exit_code == 2 and "ratio" in r.output
    assert fake_run.calls == []


def test_progress_only_at_a_terminal_and_never_under_json(fake_run, monkeypatch):
    import io

    from slt_cli import progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    assert not progress.shown(False, io.StringIO()) and not progress.shown(True, Tty())
    assert progress.shown(False, Tty())
    seen = []
    monkeypatch.setattr(progress, "shown", lambda as_json=False, stream=None: not as_json)
    real = progress.one_run
    monkeypatch.setattr(progress, "one_run", lambda *a, **k: seen.append(a) or real(*a, **k))
    r = CliRunner().invoke(cli, ["run", "ucs", "--profile", "smoke"])
    assert r.exit_code == 0, r.output
    desc, seconds, how, enabled = seen[0]
    assert desc == "ucs (smoke)" and enabled and how.startswith("measured reference run") and seconds > 0
    assert "ETA" in r.output  # the bar (CliRunner mixes stderr in)
    r = CliRunner().invoke(cli, ["run", "ucs", "--json"])
    assert seen[1][3] is False and "ETA" not in r.output
