"""Run one spec with the real runner in a process of its own and print what it cost (one JSON line).

A process of its own so that RUSAGE_CHILDREN holds exactly the one YADE child of this run: its CPU time
(user + system) and its peak RSS (ru_maxrss is a maximum over reaped children, so two runs in one
process would share it).  The caller makes the packing first (in its own call), so a test run here
launches nothing but the test.

    python benchmarks/measure_one.py SPEC_JSON OUT_DIR [TIMEOUT]
"""

from __future__ import annotations

import json
import os
import resource
import sys
import time


def main(argv: list[str]) -> int:
    spec = json.loads(argv[1])
    out_dir = argv[2]
    timeout = float(argv[3]) if len(argv) > 3 and argv[3] else None
    from slt_cli.engine import runner
    from slt_cli.engine.profile import YadeProfile

    profile = YadeProfile.load()
    inline = None
    if spec.get("kind") != "packing":
        # normally made by the caller already; if the templates changed since (new packing key),
        # make it here, before the clock starts, and say so (its peak RSS then shares ru_maxrss)
        pack = runner.ensure_packing(spec, out_dir, profile=profile, timeout=timeout)
        inline = pack is not None and not pack.cached
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    load0 = os.getloadavg()[0]
    t0 = time.monotonic()
    res = runner.run_one(spec, out_dir, profile=profile, timeout=timeout)
    elapsed = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = {
        "key": res.key, "kind": res.kind, "status": res.status, "reason": res.reason,
        "cached": res.cached, "path": str(res.path), "attempts": res.attempts,
        "wall_script_s": res.wall_time,          # the script's own clock (result file attribute)
        "wall_process_s": elapsed,               # launch to exit, incl. importing YADE
        "cpu_s": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
        "cpu_user_s": after.ru_utime - before.ru_utime,
        "max_rss_mb": after.ru_maxrss / 1024.0,  # KiB on Linux
        "packing_made_inline": inline,
        "load_before": load0, "load_after": os.getloadavg()[0],
    }
    print("SLT-BENCH " + json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
