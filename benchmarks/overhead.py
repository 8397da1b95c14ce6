"""slt's cost per particle-step against bare YADE stepping of the same scene (issue 11, item 2).

    .venv/bin/python benchmarks/overhead.py RUN_DIR [RUN_DIR ...] [--bench-dir slt-out/bench]
        [--json STORE.json] [--in-run-only] [--note LINE] [--markdown docs/benchmarks.md]

RUN_DIR is a finished run's folder (``script.py`` and ``result.h5``, as `slt run` leaves them). For each:

1. **slt**: the run's own CPU time, ``cpu_time`` of its result file (process CPU from the start of the
   script to writing the result: YADE's import, the set-up, the stepping and every per-sample hook; its
   ``cpu_stepping`` is the part spent in ``advance``). A result without it (made by an older template)
   is run again as it is, in a process of its own, and timed by RUSAGE_CHILDREN.
2. **bare**: the same script is executed up to its first stepping call (same packing, disks, walls,
   engines, bonds, dt, platen velocities; ``advance`` or, in shear and biaxial, the pressure wall's
   ``advance_mean``) and then steps the same number of steps as the slt run took, in a bare
   ``O.step()`` loop with no hook; only that loop is timed (process CPU time).

Both have the same disks and steps, so the ratio of the two CPU times is the ratio per particle-step.
The bare loop's first call is made where the scene's own loop makes its first ``advance`` (a scene with a
confinement stage steps its first block there), so every engine the scene installed is in it.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

# Executed by Debian's python with YADE: runs the script's set-up, then `steps` bare steps, timed.
BARE = r'''
import json, sys, time
script, steps, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
src = open(script).read()
head, sep, tail = src.rpartition("\nfinish(")
assert sep, "no finish(...) call in " + script
g = {"__name__": "slt_bare"}
exec(compile(head.replace("OUTPUT = ", "OUTPUT = %r or " % (out + ".unused"), 1), script, "exec"), g)


class Done(Exception):
    pass


def bare_advance(n):
    O = g["O"]
    left = steps - O.iter
    step = O.step
    t0 = time.process_time()
    for _ in range(max(0, left)):
        step()
    cpu = time.process_time() - t0
    nd = len(g["CBM"]["disks"])
    print("SLT-BARE " + json.dumps({"steps": max(0, left), "from_iter": O.iter - max(0, left),
                                   "cpu_s": cpu, "n_disks": nd}))
    raise Done()


g["advance"] = bare_advance
if "PressureWall" in g:  # shear and biaxial step through the pressure wall's mean-reading loop too
    g["PressureWall"].advance_mean = lambda self, n, face: bare_advance(n)
try:
    g["run"]()
except Done:
    pass
'''


def _child_cpu(cmd: list[str], env: dict, cwd: str) -> tuple[float, subprocess.CompletedProcess]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), proc


def _bare(prof, env, copy: Path, steps: int, tmp: str) -> dict:
    """The bare stepping of script copy: SLT-BARE's steps and CPU seconds."""
    bare_py = Path(tmp) / "bare.py"
    bare_py.write_text(BARE)
    _, proc = _child_cpu([prof.python, str(bare_py), str(copy), str(steps), str(Path(tmp) / "result.h5")],
                         env, tmp)
    line = next((ln for ln in proc.stdout.splitlines() if ln.startswith("SLT-BARE ")), None)
    if line is None:
        raise RuntimeError(f"{copy}: bare stepping failed: {proc.stderr.strip()[-300:]}")
    return json.loads(line[len("SLT-BARE "):])


def measure(run_dir: Path, bare: bool = True) -> dict:
    """The run's own CPU (its result file, else the script run again) and, with bare, the bare script's."""
    import h5py

    from slt_cli.engine.profile import YadeProfile

    prof = YadeProfile.load()
    env = prof.env()
    with h5py.File(run_dir / "result.h5", "r") as f:
        steps, kind = int(f.attrs["steps"]), str(f.attrs["kind"])
        n_disks = int(f["specimen"].attrs["n_disks"])
        own = {k: float(f.attrs[k]) for k in ("cpu_time", "cpu_stepping", "wall_time") if k in f.attrs}
    row = {"run": str(run_dir), "kind": kind, "n_disks": n_disks, "steps_recorded": steps,
           "cpu_stepping_s": own.get("cpu_stepping"),
           "ratio_in_run": (own["cpu_time"] / own["cpu_stepping"]) if own.get("cpu_stepping") else None,
           "measured_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "loadavg": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory(prefix="slt-overhead-") as tmp:
        out = os.path.join(tmp, "result.h5")
        copy = Path(tmp) / "script.py"
        copy.write_text((run_dir / "script.py").read_text().replace("OUTPUT = ", f"OUTPUT = {out!r} or ", 1))
        if "cpu_time" in own:
            cpu_slt, steps_again = own["cpu_time"], steps
        else:  # a result of an older template: run it again, timed from outside
            cpu_slt, proc = _child_cpu(prof.command(copy), env, tmp)
            if proc.returncode != 0:
                raise RuntimeError(f"{run_dir}: slt script failed: {proc.stderr.strip()[-300:]}")
            with h5py.File(out, "r") as f:
                steps_again = int(f.attrs["steps"])
        row.update(steps=steps_again, slt_cpu_s=cpu_slt,
                   slt_us_per_particle_step=cpu_slt / (n_disks * steps_again) * 1e6)
        if bare:
            b = _bare(prof, env, copy, steps_again, tmp)
            per_bare = b["cpu_s"] / (n_disks * b["steps"]) if b["steps"] else float("nan")
            row.update(bare_cpu_s=b["cpu_s"], bare_steps=b["steps"], bare_us_per_particle_step=per_bare * 1e6,
                       ratio=row["slt_us_per_particle_step"] / (per_bare * 1e6))
    return row


def markdown(rows: list[dict], notes=()) -> list[str]:
    out = ["## 8. slt's overhead against bare stepping (measured)", "",
           "`benchmarks/overhead.py` (issue 11): per particle-step, one thread. *In the run*: the result's "
           "`cpu_time` (process CPU from the script's start to its result: imports, set-up, stepping, every "
           "hook) over its `cpu_stepping` (CPU inside the stepping loops `advance` and the pressure wall's "
           "`advance_mean`: the same steps of the same packing with no hook), measured in one run. *Bare "
           "script*: the same script's set-up, then the same number of bare `O.step()` calls in another "
           "process, timed alone; on a shared machine the two processes see different loads, so this ratio "
           "carries that noise (the in-run one does not). The hooks (templates _common, _cbm, _cbm_state): "
           "positions and kinetic energy from YADE's C++ (utils.coordsAndDisplacements, utils.kineticEnergy), "
           "the divergence check on those arrays, fix_new_contacts and bond_state in one pass over the "
           "interactions per sample (scan_contacts), the time-step bound updated from the contacts made and gone "
           "since the last sample with a full bound every 20 samples.", ""]
    out += [f"- {n}" for n in notes] + ([""] if notes else [])
    out += ["| kind | disks | steps | slt CPU s | stepping in the run s | in-run ratio | bare script CPU s | "
            "ratio to the bare script | load | measured |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        inrun = f"**{r['ratio_in_run']:.3f}**" if r.get("ratio_in_run") else "n/a"
        step = f"{r['cpu_stepping_s']:.1f}" if r.get("cpu_stepping_s") else "n/a"
        bare = (f"{r['bare_cpu_s']:.1f}", f"{r['ratio']:.3f}") if r.get("bare_cpu_s") else ("not run", "n/a")
        out.append(f"| {r['kind']} | {r['n_disks']} | {r['steps']} | {r['slt_cpu_s']:.1f} | {step} | {inrun} | "
                   f"{bare[0]} | {bare[1]} | {r.get('loadavg', 0):.1f} | {r['measured_at']} |")
    return out


def bench_runs(bench_dir: Path, profile: str = "fast") -> list[Path]:
    """The run folders of each test's default run at `profile` in make bench's folder: seed 1, rate x1,
    dt 0.7 (benchmarks/accuracy.py's rows), else section 1's per-kind runs."""
    data = json.loads((bench_dir / "measurements.json").read_text())
    keys = {r["test"]: r["run"] for r in data.get("accuracy_all", [])
            if (r["profile"], r["seed"], r["rate_factor"], r["dt_safety"]) == (profile, 1, 1.0, 0.7)}
    for label, v in data.get("kinds", {}).get(profile, {}).items():
        if label != "ucs-elastic":
            keys.setdefault(label, v["run"])
    return [bench_dir / "runs" / k for k in keys.values() if (bench_dir / "runs" / k / "result.h5").exists()]


def _line(r: dict) -> str:
    bare = (f"  bare {r['bare_cpu_s']:7.1f} s CPU ({r['bare_steps']} steps)  ratio {r['ratio']:.3f}"
            if r.get("bare_cpu_s") else "")
    inrun = f"  in the run: cpu_time / cpu_stepping {r['ratio_in_run']:.3f}" if r.get("ratio_in_run") else ""
    return f"{r['kind']:10s} {r['n_disks']:6d} disks {r['steps']:7d} steps  slt {r['slt_cpu_s']:7.1f} s CPU{bare}{inrun}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", type=Path)
    ap.add_argument("--bench-dir", type=Path, default=None, help="measure make bench's fast runs of every kind")
    ap.add_argument("--json", type=Path, default=None,
                    help="the measurements kept (a run measured there is not measured again) [BENCH_DIR/overhead.json]")
    ap.add_argument("--in-run-only", action="store_true", help="no bare script: the result files' own ratio")
    ap.add_argument("--markdown", type=Path, default=None, help="put the section into this file")
    ap.add_argument("--note", action="append", default=[],
                    help="a line for the section (kept in the store; given again, they replace the kept ones)")
    args = ap.parse_args(argv)
    store = args.json or (args.bench_dir / "overhead.json" if args.bench_dir else None)
    saved = json.loads(store.read_text()) if store and store.exists() else {}
    kept, notes = saved.get("rows", []), args.note or saved.get("notes", [])
    done = {(r["run"], bool(r.get("bare_cpu_s"))) for r in kept}
    for d in list(args.runs) + (bench_runs(args.bench_dir) if args.bench_dir else []):
        if (str(d), True) in done or (args.in_run_only and (str(d), False) in done):
            continue
        r = measure(d, bare=not args.in_run_only)
        kept = [k for k in kept if k["run"] != r["run"]] + [r]
        print(_line(r), flush=True)
        if store:
            store.write_text(json.dumps({"rows": kept, "notes": notes}, indent=1))
    if store and args.note:
        store.write_text(json.dumps({"rows": kept, "notes": notes}, indent=1))
    if args.markdown:
        from benchmarks.sections import splice
        splice(args.markdown, "overhead", markdown(kept, notes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
