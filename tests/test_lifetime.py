"""engine.lifetime: a run started after die_with_worker() dies when the process that waits on it is killed.

Budget: two helper processes and two `sleep` children, about a second.
"""

import os
import signal
import subprocess
import sys
import time

import pytest

HELPER = """
import subprocess, sys, time
from slt_cli.engine import lifetime
if sys.argv[1] == "die":
    assert lifetime.die_with_worker()
child = subprocess.Popen(["sleep", "30"], start_new_session=True, preexec_fn=lifetime.preexec_fn())
print(child.pid, flush=True)
time.sleep(60)
"""


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _orphan_after_kill(mode: str) -> tuple[int, bool]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    helper = subprocess.Popen([sys.executable, "-c", HELPER, mode], stdout=subprocess.PIPE, text=True, env=env)
    child = int(helper.stdout.readline())
    assert _alive(child)
    helper.send_signal(signal.SIGKILL)
    helper.wait()
    deadline = time.monotonic() + 2
    while _alive(child) and time.monotonic() < deadline:
        time.sleep(0.02)
    return child, _alive(child)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_run_dies_with_its_worker_only_when_asked():
    _, alive = _orphan_after_kill("die")
    assert not alive
    child, alive = _orphan_after_kill("keep")  # the default: a run outlives a killed parent
    try:
        assert alive
    finally:
        os.kill(child, signal.SIGKILL)
