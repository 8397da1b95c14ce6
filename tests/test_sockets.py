"""A running slt simulation holds no listening socket (the `yade` launcher would open two).

Budget: one real YADE run of 2 spheres kept alive 2.5 s (5-11 s with the import, measured here).
"""

import os
import re
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from slt_cli.engine import runner
from slt_cli.engine.profile import YadeProfile

from fake_yade import scene

TCP_LISTEN = "0A"


def session_pids(leader: int) -> list[int]:
    """The leader and every process in its session (a run's process group lives there)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(entry) == leader or int(fields[3]) == leader:  # fields[3]: session id
            pids.append(int(entry))
    return pids


def socket_inodes(pid: int) -> set[str]:
    inodes = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    for fd in fd_dir.iterdir():
        try:
            m = re.fullmatch(r"socket:\[(\d+)\]", os.readlink(fd))
        except OSError:
            continue
        if m:
            inodes.add(m.group(1))
    return inodes


def listening(inodes: set[str]) -> list[str]:
    """Entries of /proc/net/{tcp,tcp6} in LISTEN and bound /proc/net/{udp,udp6} owning these inodes."""
    found = []
    for table in ("tcp", "tcp6", "udp", "udp6"):
        path = Path("/proc/net") / table
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            cols = line.split()
            local, state, inode = cols[1], cols[3], cols[9]
            if inode not in inodes:
                continue
            # UDP has no LISTEN: a socket bound to a port receives from anyone.
            if (table.startswith("tcp") and state == TCP_LISTEN) or (
                    table.startswith("udp") and not local.endswith(":0000")):
                found.append(f"{table} {local} inode {inode}")
    return found


def listening_of_session(leader: int) -> list[str]:
    out = []
    for pid in session_pids(leader):
        try:
            out += [f"pid {pid}: {s}" for s in listening(socket_inodes(pid))]
        except OSError:
            pass  # exited meanwhile
    return out


def test_the_check_sees_a_listening_socket():
    """Positive control: a child that listens on TCP and binds UDP is caught."""
    code = ("import socket, sys, time\n"
            "t = socket.socket(); t.bind(('127.0.0.1', 0)); t.listen()\n"
            "u = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); u.bind(('127.0.0.1', 0))\n"
            "print('READY', flush=True); time.sleep(30)\n")
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                             start_new_session=True)
    try:
        assert child.stdout.readline().strip() == "READY"
        found = listening_of_session(child.pid)
        assert any(f.split(": ")[1].startswith("tcp ") for f in found), found
        assert any(f.split(": ")[1].startswith("udp ") for f in found), found
    finally:
        child.kill()
        child.wait()


def test_a_client_socket_is_not_counted_as_listening():
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen()
    cli = socket.create_connection(srv.getsockname())
    try:
        mine = socket_inodes(os.getpid())
        cli_inode = str(os.fstat(cli.fileno()).st_ino)
        assert cli_inode in mine
        assert listening({cli_inode}) == []
        assert listening({str(os.fstat(srv.fileno()).st_ino)})  # and the server is
    finally:
        cli.close()
        srv.close()


def alive_context(spec, output, packing_path, run_key, template_hash):
    return {**scene.context(spec, output, packing_path, run_key, template_hash), "seconds": 2.5}


@pytest.mark.yade
@pytest.mark.timeout(120)
def test_a_running_simulation_holds_no_listening_socket(tmp_path, monkeypatch):
    for var in ("SLT_YADE_PYTHON", "SLT_YADE_PYTHONPATH", "SLT_YADE_THREADS"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.chdir(tmp_path)
    profile = YadeProfile.load()
    if profile.problems():
        pytest.skip(f"YADE unusable here: {profile.problems()[0]}")
    class Alive:  # a registry of one kind: no packing, the alive template
        packing_spec = staticmethod(lambda spec: None)
        template_for = staticmethod(lambda spec: "alive.py.j2")
        context = staticmethod(alive_context)
    runner.reset_stop()
    spec = {"kind": "alive", "seed": 1}
    planned = runner.plan_run(spec, str(scene.TEMPLATES), Alive())
    ready = planned.folder(tmp_path) / "ready"
    got = {}
    th = threading.Thread(target=lambda: got.setdefault(
        "r", runner.run_one(spec, tmp_path, profile=profile, timeout=60,
                            template_root=str(scene.TEMPLATES), kinds=Alive())))
    th.start()
    deadline = time.monotonic() + 60
    while not ready.exists() and time.monotonic() < deadline and th.is_alive():
        time.sleep(0.05)
    assert ready.exists(), "the YADE script never got going; see its log.txt"
    time.sleep(0.1)
    pid = int(ready.read_text())
    assert Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[0] == profile.python.encode()
    assert pid in session_pids(pid)
    for _ in range(3):  # look a few times while it steps, not just once
        assert listening_of_session(pid) == []
        time.sleep(0.4)
    th.join(60)
    r = got["r"]
    assert r.ok, (r.reason, r.log.read_text()[-2000:])
    assert r.path.exists()
