"""More of the standing corpus of bad inputs (issue 23): inputs that hung slt, tracebacks on bad
values, nonsense that started real runs, damaged results used as good.  Same promise as
tests/test_bad_inputs.py, whose helpers this reuses: the documented exit code, exactly one
``slt: error:`` line naming the file, field or option, no traceback, no partial file.  Cases that
used to hang run in a child process with a deadline and a memory cap, so a regression fails
instead of hanging the suite.
"""

from __future__ import annotations

import os
import resource
import socket
import subprocess
import sys
import threading

import pytest
from click.testing import CliRunner

from slt_cli.cli import cli

from test_bad_inputs import GOOD_YAML, REPO, check_one_error_line, folder, yaml_with  # noqa: F401


def alias_bomb(levels: int, where: str = "top") -> str:
    """A billion-laughs YAML: each level an anchored list of 9 aliases of the one below."""
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    lines += [f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, levels)]
    if where == "top":
        return "\n".join(lines) + "\n" + GOOD_YAML
    # the anchors first, in a list of options; the bomb in a field whose error quotes its value
    anchors = "\n".join("    - " + ln.split(": ", 1)[1] for ln in lines)
    return "options:\n  targets:\n" + anchors + "\n" + yaml_with("name: sandstone", f"name: *a{levels - 1}")


SEED30 = "123456789012345678901234567890"

FILES = {
    "bomb9.yaml": alias_bomb(9),
    "bomb7_in_name.yaml": alias_bomb(7, "name"),
    "bomb3_in_name.yaml": alias_bomb(3, "name"),
    "power.yaml": yaml_with("ucs: 64 MPa", "ucs: 9**9**9**9 MPa"),
    "deep.yaml": GOOD_YAML + "x: " + "[" * 50_000 + "]" * 50_000 + "\n",
    "huge.yaml": GOOD_YAML + "# " + "x" * 2_000_000 + "\n",
    "digits400.yaml": yaml_with("ucs: 64 MPa", "ucs: " + "9" * 400),
    "ratio_nan.yaml": yaml_with("ratio: 2", "ratio: .nan"),
    "mu_inf.yaml": GOOD_YAML + "options:\n  mu: .inf\n",
    "mu_1e300.yaml": GOOD_YAML + "options:\n  mu: 1e300\n",
    "seed30.yaml": GOOD_YAML + "options:\n  seed: " + SEED30 + "\n",
    "rmin_2um.yaml": yaml_with("rmin: 0.2 mm", "rmin: 0.002 mm"),
    "rmin_20um.yaml": yaml_with("rmin: 0.2 mm", "rmin: 0.02 mm"),
}

# (id, argv, exit code, fragments the one error line must hold)
CASES = [
    # -- item 4: inputs that hung ----------------------------------------------------------------
    ("yaml-alias-bomb-9-levels", ["calibrate", "bomb9.yaml", "--analytic"], 2,
     ["bomb9.yaml:", "expands to more than 10000 values"]),
    ("yaml-alias-bomb-7-levels-in-a-field", ["calibrate", "bomb7_in_name.yaml", "--analytic"], 2,
     ["bomb7_in_name.yaml:", "expands to more than 10000 values"]),
    ("yaml-unit-arithmetic", ["calibrate", "power.yaml", "--analytic"], 2,
     ["power.yaml: lab.ucs: cannot read '9**9**9**9 MPa' as a stress"]),
    ("run-unit-arithmetic", ["run", "ucs", "--sigma-cn", "9**9**9**9 MPa"], 2,
     ["--sigma-cn: cannot read '9**9**9**9 MPa' as a stress"]),
    ("yaml-too-large", ["calibrate", "huge.yaml", "--analytic"], 2, ["huge.yaml: larger than 1000 kB"]),
    ("yaml-endless-device", ["calibrate", "/dev/zero", "--analytic"], 2, ["/dev/zero: larger than 1000 kB"]),
    # -- item 5: tracebacks on bad values --------------------------------------------------------
    ("yaml-list-50000-deep", ["calibrate", "deep.yaml", "--analytic"], 2,
     ["deep.yaml:", "nested deeper than 20 levels"]),
    ("yaml-400-digit-integer", ["calibrate", "digits400.yaml", "--analytic"], 2,
     ["digits400.yaml: lab.ucs: must be a finite number", "(400 characters)"]),
    ("yaml-ratio-nan", ["calibrate", "ratio_nan.yaml", "--analytic"], 2,
     ["ratio_nan.yaml: particles.ratio: must be a finite number", "got nan"]),
    ("yaml-mu-inf-analytic", ["calibrate", "mu_inf.yaml", "--analytic"], 2,
     ["mu_inf.yaml: options.mu: implausibly large friction coefficient inf; at most 10"]),
    ("yaml-mu-inf-simulated", ["calibrate", "mu_inf.yaml", "--profile", "smoke", "--out", "o"], 2,
     ["mu_inf.yaml: options.mu: implausibly large friction coefficient inf; at most 10"]),
    ("fit-figures-unwritable", ["fit", "C", "--out", "fit_ok", "--to", "t", "--figures", "/proc/slt-figs"], 3,
     ["--figures /proc/slt-figs: cannot create"]),
    # -- item 6: nonsense that started real runs ----------------------------------------------------
    ("run-seed-30-digits", ["run", "ucs", "--seed", SEED30, "--profile", "smoke", "--out", "o"], 2,
     ["'--seed'", "0<=x<=2147483647"]),
    ("plan-seed-30-digits", ["run-plan", "C", "--seed", SEED30, "--profile", "smoke", "--out", "o"], 2,
     ["'--seed'", "0<=x<=2147483647"]),
    ("yaml-seed-30-digits", ["calibrate", "seed30.yaml", "--profile", "smoke", "--out", "o"], 2,
     ["seed30.yaml: options.seed: must be at most 2147483647"]),
    ("run-rmin-2um", ["run", "ucs", "--rmin", "0.002", "--profile", "smoke", "--out", "o"], 2,
     ["--rmin: 0.002 mm: the smoke ucs specimen would hold about 3,673,546 disks (at most 1,000,000)"]),
    ("yaml-rmin-2um", ["calibrate", "rmin_2um.yaml", "--profile", "smoke", "--out", "o"], 2,
     ["rmin_2um.yaml: particles.rmin: 0.002 mm: the smoke", "disks (at most 1,000,000)"]),
    ("yaml-rmin-2um-dry-run", ["calibrate", "rmin_2um.yaml", "--profile", "smoke", "--dry-run"], 2,
     ["rmin_2um.yaml: particles.rmin: 0.002 mm"]),
    # -- item 8: damaged results.csv ----------------------------------------------------------------
    *[(f"fit-{name.replace('_', '-')}", ["fit", "C", "--out", f"fit_{name}", "--to", "t", "--no-figures"], 5,
       [f"fit_{name}/plans/C/results.csv", fragment]) for name, fragment in [
        ("truncated", "row 16: status is blank (the table was cut short?)"),
        ("truncated_at_a_row", "19 rows, but plan C has 30 runs"),
        ("nan_fc", "row 2: fc_MPa nan of an ok run is not a finite number"),
        ("inf_fc", "row 2: fc_MPa inf of an ok run is not a finite number"),
        ("negated_fc", "of an ok run must be > 0"),
        ("duplicated", "row 3: index 0 appears twice"),
        ("nul", "NUL bytes"),
        ("bogus_status", "row 5: status 'bogus' is not one of ok, failed, timeout, crashed, missing"),
        ("huge_profile", "row 2: profile 'huge' is not one of smoke, fast, paper"),
        ("no_fc_column", "missing column fc_MPa"),
        ("wrong_inputs", "row 7: sigma_cn_MPa 999, but run 5 of plan C has 5"),
    ]],
    # -- item 12: a physical range for mu ----------------------------------------------------------
    ("yaml-mu-1e300", ["calibrate", "mu_1e300.yaml", "--analytic"], 2,
     ["mu_1e300.yaml: options.mu: implausibly large friction coefficient 1e+300; at most 10"]),
    ("run-mu-1e300", ["run", "ucs", "--mu", "1e300"], 2, ["--mu: implausibly large (1e+300); at most 10"]),
]

# Cases that hung (or grew memory without bound) before their fix: a child process, bounded.
HANGS = ["yaml-alias-bomb-9-levels", "yaml-alias-bomb-7-levels-in-a-field", "yaml-unit-arithmetic",
         "run-unit-arithmetic", "yaml-endless-device"]
DEADLINE = 30  # s; each answers in about a second
MEMORY_CAP = 2 << 30  # bytes of address space for the child


@pytest.fixture
def more(folder):
    from fake_yade import synthetic
    from slt_cli.plans import results

    for name, content in FILES.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(content)
    good = results.results_path("C", folder / "fit_ok")  # a plan C table that fits (known coefficients)
    good.parent.mkdir(parents=True)
    frame = synthetic.results_frame("C", noise=0.005)
    frame.to_csv(good, index=False)
    for name, damage in DAMAGED_TABLES.items():
        path = results.results_path("C", folder / f"fit_{name}")
        path.parent.mkdir(parents=True)
        damaged = damage(frame.copy(), good.read_text())
        (path.write_text if isinstance(damaged, str) else path.write_bytes)(damaged)
    return folder


def _csv(frame) -> str:
    return frame.to_csv(index=False)


def _set(col, value, row=0):
    def damage(frame, _):
        frame[col] = frame[col].astype(object)
        frame.loc[row, col] = value
        return _csv(frame)
    return damage


# item 8: results.csv damaged in the ways `slt fit` fitted (or half-refused) before
DAMAGED_TABLES = {
    "truncated": lambda frame, text: text[: len(text) // 2],
    "truncated_at_a_row": lambda frame, text: "".join(text.splitlines(keepends=True)[:20]),
    "nan_fc": _set("fc_MPa", float("nan")),
    "inf_fc": _set("fc_MPa", float("inf")),
    "negated_fc": lambda frame, _: _csv(frame.assign(fc_MPa=-frame["fc_MPa"])),
    "duplicated": lambda frame, _: _csv(frame.iloc[[0, *range(len(frame) - 1)]]),
    "nul": lambda frame, text: text[:300].encode() + b"\x00\x00" + text[302:].encode(),
    "bogus_status": _set("status", "bogus", row=3),
    "huge_profile": _set("profile", "huge"),
    "no_fc_column": lambda frame, _: _csv(frame.drop(columns=["fc_MPa"])),
    "wrong_inputs": _set("sigma_cn_MPa", 999.0, row=5),
}


@pytest.mark.parametrize("name, argv, code, fragments", [c for c in CASES if c[0] not in HANGS],
                         ids=[c[0] for c in CASES if c[0] not in HANGS])
def test_bad_input(more, name, argv, code, fragments):
    result = CliRunner().invoke(cli, argv, catch_exceptions=True)
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{type(result.exception).__name__}: {result.exception}")
    check_one_error_line(result.exit_code, result.stderr, fragments, code)
    assert not list(more.rglob("*.tmp")), "a bad input left a partial file"


def _cap_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


def run_bounded(argv, cwd, timeout=DEADLINE, env=None):
    env = dict(os.environ, PYTHONPATH=str(REPO), **(env or {}))
    try:
        return subprocess.run([sys.executable, "-m", "slt_cli", *argv], capture_output=True, text=True,
                              env=env, cwd=cwd, timeout=timeout, preexec_fn=_cap_memory)
    except subprocess.TimeoutExpired:
        pytest.fail(f"slt {' '.join(argv)} gave no answer within {timeout} s")


@pytest.mark.parametrize("name", HANGS)
def test_input_that_hung_answers_at_once(more, name):
    _, argv, code, fragments = next(c for c in CASES if c[0] == name)
    proc = run_bounded(argv, more)
    check_one_error_line(proc.returncode, proc.stderr, fragments, code)


def test_an_error_line_quotes_a_value_briefly(more):
    """7 alias levels used to print a 39 MB 'one line'; 3 levels (729 values) stay under the node
    bound, and the error line must still be short."""
    result = CliRunner().invoke(cli, ["calibrate", "bomb3_in_name.yaml", "--analytic"])
    check_one_error_line(result.exit_code, result.stderr, ["bomb3_in_name.yaml: name:"], 2)
    assert len(result.stderr) < 400, len(result.stderr)


# -- item 4: --scheduler pointing at a server that is not Dask --------------------------------------

class _Server:
    """A TCP server on 127.0.0.1 that this test starts: ``answer`` is sent on each connection
    (None: stay silent, as an HTTP server does until it has a whole request; b"": hang up)."""

    def __init__(self, answer: bytes | None):
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.answer = answer
        self.conns = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            if self.answer == b"":
                conn.close()
            elif self.answer is not None:
                conn.sendall(self.answer)

    def close(self):
        for c in self.conns:
            c.close()
        self.sock.close()


@pytest.mark.parametrize("answer, fragment", [
    (None, "no Dask handshake within 1 s"),
    (b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n", "is not a Dask handshake"),
    (b"", "closed the connection without a Dask handshake"),
], ids=["silent-like-http", "answers-http", "closes"])
def test_scheduler_that_is_not_dask_is_one_line_and_bounded(more, monkeypatch, answer, fragment):
    from slt_cli.engine import dask_executor

    monkeypatch.setattr(dask_executor, "HANDSHAKE_TIMEOUT", 1.0)
    server = _Server(answer)
    address = f"tcp://127.0.0.1:{server.port}"
    box = {}

    def invoke():
        box["result"] = CliRunner().invoke(cli, ["run-plan", "C", "--executor", "dask", "--scheduler", address,
                                                 "--profile", "smoke", "--out", "o"])

    worker = threading.Thread(target=invoke, daemon=True)
    worker.start()
    worker.join(30)
    server.close()
    assert not worker.is_alive(), "slt still waits for a server that is not Dask after 30 s"
    result = box["result"]
    check_one_error_line(result.exit_code, result.stderr, [f"--scheduler {address}:", fragment], 3)


# -- item 5: SLT_ROOT pointing nowhere, tables lost to a figure that cannot be written ---------------

@pytest.mark.parametrize("argv", [["theory", "--theta", "30", "--kk", "3"], ["compare", "paper", "yade"],
                                  ["calibrate", "good.yaml", "--analytic"], ["run-plan", "C", "--dry-run"]],
                         ids=lambda a: a[0])
def test_slt_root_nowhere_is_one_line(more, argv):
    proc = run_bounded(argv, more, env={"SLT_ROOT": str(more / "nowhere")})
    check_one_error_line(proc.returncode, proc.stderr, [f"SLT_ROOT={more / 'nowhere'}: not an slt install"], 3)


def test_help_with_slt_root_nowhere_has_no_traceback(more):
    proc = run_bounded(["--help"], more, env={"SLT_ROOT": str(more / "nowhere")})
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    assert "theory" in proc.stdout


def test_lookup_of_nan_is_a_table_error():
    from slt_cli import lookup
    from slt_cli.errors import TableError

    with pytest.raises(TableError, match="ratio must be a finite number, got nan"):
        lookup.load("paper").lookup("K_B", rmin=2e-4, ratio=float("nan"))


def test_fit_writes_its_tables_before_a_figure_fails(more, monkeypatch):
    """The figures used to be drawn first: a folder that refused one lost the fitted tables."""
    from slt_cli.plans import figures

    def refuse(plan, frame, result, folder):
        raise PermissionError(13, "Permission denied", str(folder))

    monkeypatch.setattr(figures, "figures", refuse)
    result = CliRunner().invoke(cli, ["fit", "C", "--out", "fit_ok", "--to", "t"])
    check_one_error_line(result.exit_code, result.stderr,
                         ["cannot write the figures of plan C (Permission denied)", "tables were written to t"], 3)
    assert sorted(p.name for p in (more / "t").glob("*.csv")) == ["table07.csv"]


# -- item 6: what was refused started nothing; a long run is announced with its cost -------------------

@pytest.mark.parametrize("name", ["run-seed-30-digits", "yaml-seed-30-digits", "run-rmin-2um", "yaml-rmin-2um"])
def test_nonsense_starts_no_run(more, name):
    from fake_yade.fixtures import FakeYade

    _, argv, code, fragments = next(c for c in CASES if c[0] == name)
    fake = FakeYade(more / "fake")
    result = CliRunner().invoke(cli, argv)
    check_one_error_line(result.exit_code, result.stderr, fragments, code)
    assert fake.calls() == [] and not (more / "o" / "runs").exists()


def test_a_run_of_hours_is_announced_with_its_cost(more):
    """rmin 10 µm in the smoke UCS: 144 000 disks, ~8000x the usual N·L/Rmin; it used to start silently
    (the estimate was the usual specimen's 15 s)."""
    result = CliRunner().invoke(cli, ["run", "ucs", "--rmin", "0.01", "--profile", "smoke", "--out", "o"])
    assert result.exit_code == 0, result.output
    warnings = [ln for ln in result.stderr.splitlines() if ln.startswith("slt: warning: ")]
    assert len(warnings) == 1 and "estimated at" in warnings[0] and "scaled by N·L/Rmin" in warnings[0], warnings
    assert " h (" in warnings[0] or " d (" in warnings[0], warnings[0]
    usual = CliRunner().invoke(cli, ["run", "ucs", "--profile", "smoke", "--out", "o"])
    assert usual.exit_code == 0 and "warning" not in usual.stderr


def test_the_dry_run_scales_a_guess_to_the_specimen(more):
    """The dry run said 2-4 min for any Rmin (the guess for the usual specimen, unscaled)."""
    result = CliRunner().invoke(cli, ["calibrate", "rmin_20um.yaml", "--profile", "smoke", "--dry-run"])
    assert result.exit_code == 0, result.output
    line = next(ln for ln in result.stdout.splitlines() if ln.startswith("estimated time:"))
    assert "min" not in line.split("[")[0] and "ucs/smoke" in line and "scaled by N·L/Rmin" in line, line


# -- item 9: damaged results used as good -----------------------------------------------------------

def _smoke_ucs(folder):
    """slt run ucs (fake YADE) in folder/o: (the result path, the fake, the CLI outcome)."""
    from fake_yade.fixtures import FakeYade
    from slt_cli.commands import run as run_cmd
    from slt_cli.engine import runner

    fake = FakeYade(folder / "fake")
    out = CliRunner().invoke(cli, ["run", "ucs", "--profile", "smoke", "--out", "o"])
    assert out.exit_code == 0, out.output
    planned = runner.plan_run(run_cmd.build_spec("ucs", "smoke", 1, {}))
    return planned, planned.result_path(folder / "o"), fake


def test_a_result_is_sealed_with_its_sha256(more):
    import hashlib

    _, result, _ = _smoke_ucs(more)
    digest, name = result.with_name("result.h5.sha256").read_text().split()
    assert name == "result.h5" and digest == hashlib.sha256(result.read_bytes()).hexdigest()


def test_a_result_zeroed_in_the_middle_is_set_aside_and_rerun(more):
    """4 KB zeroed in the middle: h5py still opened it, and the run counted as ok."""
    from slt_cli.engine import runner

    planned, result, fake = _smoke_ucs(more)
    data = bytearray(result.read_bytes())
    mid = len(data) // 2
    data[mid - 2048:mid + 2048] = bytes(4096)
    result.write_bytes(bytes(data))
    assert not runner.is_done(planned, more / "o")
    again = CliRunner().invoke(cli, ["run", "ucs", "--profile", "smoke", "--out", "o"])
    assert again.exit_code == 0, again.output
    notes = [ln for ln in again.stderr.splitlines() if ln.strip()]
    assert len(notes) == 1 and "does not match its checksum result.h5.sha256" in notes[0], notes
    assert len(fake.calls(kind="ucs")) == 2
    assert result.with_name("result.h5.damaged").read_bytes() == bytes(data)
    assert runner.is_done(planned, more / "o")


def test_a_truncated_result_without_a_checksum_is_rerun(more):
    """A result from before the checksums, cut short: it was 'failed, rerun to retry', never retried."""
    _, result, fake = _smoke_ucs(more)
    result.with_name("result.h5.sha256").unlink()
    result.write_bytes(result.read_bytes()[: result.stat().st_size // 2])
    again = CliRunner().invoke(cli, ["run", "ucs", "--profile", "smoke", "--out", "o"])
    assert again.exit_code == 0, again.output
    assert "cannot be read whole" in again.stderr and len(fake.calls(kind="ucs")) == 2


def test_a_result_from_before_checksums_is_sealed_when_read(more):
    planned, result, fake = _smoke_ucs(more)
    side = result.with_name("result.h5.sha256")
    side.unlink()
    again = CliRunner().invoke(cli, ["run", "ucs", "--profile", "smoke", "--out", "o"])
    assert again.exit_code == 0 and again.stderr.strip() == "", again.output
    assert side.is_file() and len(fake.calls(kind="ucs")) == 1


def test_a_deleted_spec_json_is_restored(more):
    from slt_cli.engine.spec import canonical_json

    planned, result, fake = _smoke_ucs(more)
    spec_json = planned.spec_path(more / "o")
    spec_json.unlink()
    again = CliRunner().invoke(cli, ["run", "ucs", "--profile", "smoke", "--out", "o"])
    assert again.exit_code == 0, again.output
    assert spec_json.read_text() == canonical_json(planned.spec) + "\n"
    assert len(fake.calls(kind="ucs")) == 1


def test_consolidation_does_not_take_a_damaged_result(more):
    """A result.h5 zeroed after its run is not a row to fit: it is missing, and run-plan reruns it."""
    from fake_yade.fixtures import FakeYade
    from slt_cli.plans import results

    fake = FakeYade(more / "fake")
    first = CliRunner().invoke(cli, ["run-plan", "C", "--profile", "smoke", "--out", "o"])
    assert first.exit_code == 0, first.output
    table = results.read("C", more / "o")
    victim = more / "o" / table["result"][4]
    data = bytearray(victim.read_bytes())
    data[len(data) // 2:len(data) // 2 + 4096] = bytes(4096)
    victim.write_bytes(bytes(data))
    frame = results.collect("C", more / "o", profile="smoke")
    assert frame["status"][4] == results.MISSING and "checksum" in frame["reason"][4]
    assert (frame["status"].drop(4) == "ok").all()
    calls = len(fake.calls())
    again = CliRunner().invoke(cli, ["run-plan", "C", "--profile", "smoke", "--out", "o"])
    assert again.exit_code == 0, again.output
    assert len(fake.calls()) == calls + 1
    assert (results.read("C", more / "o")["status"] == "ok").all()


# -- item 12: two run-plans at once each report what they ran themselves ------------------------------

def test_two_concurrent_run_plans_report_their_own_runs(more):
    """Both used to say 'ran 30 runs': the runs the other one finished (found done under its folder's
    lock) were counted as run."""
    import json

    from fake_yade.fixtures import FakeYade

    fake = FakeYade(more / "fake").configure(mode="slow", sleep=0.3, kinds=("ucs",))
    env = dict(os.environ, PYTHONPATH=str(REPO), **fake.env())
    argv = [sys.executable, "-m", "slt_cli", "run-plan", "C", "--profile", "smoke", "--out", "o", "--json"]
    procs = [subprocess.Popen(argv, cwd=more, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    docs = []
    for proc in procs:
        out, err = proc.communicate(timeout=180)
        assert proc.returncode == 0, err
        docs.append(json.loads(out))
    ran = [d["ran"] for d in docs]
    assert sum(ran) == len(fake.calls(kind="ucs")) == 30, docs
    for d in docs:  # what a run-plan found done at its start is neither
        assert d["ran"] + d["found_done"] <= 30, d


# -- item 10: a full disk in run-plan ----------------------------------------------------------------

def test_a_full_disk_stops_run_plan_with_exit_3_and_keeps_what_finished(more, monkeypatch):
    """It ended with exit 4 (documented: 3) and listed 18 runs as crashed with key '?'."""
    import errno
    import pathlib
    import threading

    from fake_yade.fixtures import FakeYade
    from slt_cli.plans import results

    fake = FakeYade(more / "fake")
    real_write_text = pathlib.Path.write_text
    scripts = {"n": 0}
    lock = threading.Lock()

    def fills_up(self, data, *args, **kwargs):
        if self.name == "script.py.tmp" and "runs" in self.parts:
            with lock:
                scripts["n"] += 1
                full = scripts["n"] > 12
            if full:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self))
        return real_write_text(self, data, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "write_text", fills_up)
    result = CliRunner().invoke(cli, ["run-plan", "C", "--profile", "smoke", "--out", "o"])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    banner, *rest = result.stderr.splitlines()  # "30 runs in C: ... to run on 2 workers -> o"
    assert banner.startswith("30 runs in C"), banner
    check_one_error_line(result.exit_code, "\n".join(rest), ["No space left on device", "free space and rerun"], 3)
    assert "?" not in result.stdout, result.stdout
    finished = list((more / "o" / "runs").glob("*/result.h5"))
    # each finished run was launched once; a run in flight when the disk filled (2 workers) is stopped
    calls = len(fake.calls(kind="ucs"))
    assert 1 <= len(finished) <= 12 and len(finished) <= calls <= len(finished) + 2
    assert not list(more.rglob("*.tmp"))
    monkeypatch.setattr(pathlib.Path, "write_text", real_write_text)
    again = CliRunner().invoke(cli, ["run-plan", "C", "--profile", "smoke", "--out", "o"])
    assert again.exit_code == 0, again.output
    # the rerun launches exactly the runs that never finished: a stopped in-flight one again, no finished one
    stopped = calls - len(finished)
    assert len(fake.calls(kind="ucs")) == 30 + stopped and (results.read("C", more / "o")["status"] == "ok").all()


def test_a_run_that_fails_to_set_up_is_listed_with_its_key(more, monkeypatch):
    """A setup failure of one run (not the disk) is that run's failure, named by its key, not '?'."""
    from slt_cli.engine import runner
    from slt_cli.engine.executor import SyncExecutor, execute
    from slt_cli.errors import SetupError
    from slt_cli.commands import run as run_cmd

    def broken(*args, **kwargs):
        raise SetupError("template ucs.py.j2: cannot render (pretend)")

    monkeypatch.setattr(runner, "run_one", broken)
    planned = runner.plan_run(run_cmd.build_spec("ucs", "smoke", 1, {}))
    [outcome] = execute([("C", planned)], more / "o", SyncExecutor())
    assert outcome.result.key == planned.key and outcome.result.status == "crashed"
    assert outcome.result.log == planned.folder(more / "o") / runner.LOG
