"""Seed scatter against specimen size: one micro set on several packing seeds, with the smoke profile's
specimens scaled in width (and MIN_DISKS by the square), to say how large a specimen the calibration's
10 % tolerance needs.

    .venv/bin/python benchmarks/specimen_scatter.py --scale 1.5 --seeds 1-8 --out /tmp/ss [--workers 2]

Prints, per test, the mean, one seed's scatter (sd of ln value over the seeds) and the mean wall time of a
run; ``--json`` writes them for docs/profiles.md.  The scaled specimens are other runs (their keys hold the
width), so nothing of the normal profiles is touched.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from slt_cli.engine import runner, scenes  # noqa: E402
from slt_cli.engine.kinds import KINDS  # noqa: E402
from slt_cli.engine.parse import macro_properties  # noqa: E402

from benchmarks.roundtrip import parse_micro  # noqa: E402

TESTS = [("sigma_t", "brazilian", 0.0), ("fc", "ucs", 0.0), ("peak1", "biaxial", 1e6), ("peak6", "biaxial", 6e6)]


def scale_smoke(factor: float) -> None:
    """Scale every smoke specimen's width by ``factor`` in this process (and MIN_DISKS by its square)."""
    for name in ("brazilian", "ucs", "biaxial", "tension", "shear"):
        KINDS[name].widths["smoke"] = round(KINDS[name].widths["smoke"] * factor, 6)
    scenes.MIN_DISKS["smoke"] = int(round(scenes.MIN_DISKS["smoke"] * factor ** 2))


def one(micro: dict, kind: str, conf: float, seed: int, out: Path) -> dict:
    spec = scenes.test_spec(kind, micro, {"confining": conf} if kind == "biaxial" else {}, profile="smoke",
                            seed=seed)
    t0 = time.time()
    res = runner.run_one(spec, out)
    if not res.ok:
        return {"failed": res.reason}
    m = macro_properties(res.path)
    return {"value": m["sigma_t"] if kind == "brazilian" else m["fc"] if kind == "ucs" else m["sigma1_peak"],
            "E": m.get("E"), "nu": m.get("nu"), "wall": time.time() - t0}


def seeds_of(text: str) -> list[int]:
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--seeds", default="1-8")
    ap.add_argument("--micro", default="sigma_cn=40,tau_cs=28,kk=1.6,E_c=20,mu=0.6")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    scale_smoke(a.scale)
    micro = {k: v for k, v in parse_micro(a.micro).items()}
    jobs = [(name, kind, conf, s) for s in seeds_of(a.seeds) for name, kind, conf in TESTS]
    with ThreadPoolExecutor(a.workers) as pool:
        got = list(pool.map(lambda j: one(micro, j[1], j[2], j[3], a.out), jobs))
    rows = {}
    for (name, _, _, s), r in zip(jobs, got):
        rows.setdefault(name, []).append(r)
        if name == "fc":
            rows.setdefault("E", []).append({"value": r.get("E"), "wall": 0.0, **({"failed": r["failed"]}
                                                                                  if "failed" in r else {})})
            rows.setdefault("nu", []).append({"value": r.get("nu"), "wall": 0.0, **({"failed": r["failed"]}
                                                                                    if "failed" in r else {})})
    out = {"scale": a.scale, "seeds": seeds_of(a.seeds), "tests": {}}
    for name, rs in rows.items():
        v = np.array([r["value"] for r in rs if "failed" not in r and r["value"]])
        sd = float(np.std(np.log(v), ddof=1)) if len(v) > 1 else math.nan
        wall = float(np.mean([r["wall"] for r in rs if "failed" not in r]))
        out["tests"][name] = {"mean": float(v.mean()), "scatter": sd, "n": int(len(v)), "wall_s": wall,
                              "failed": sum("failed" in r for r in rs)}
        print(f"scale {a.scale:g} {name:8s} mean {v.mean():.4g} scatter {sd:.3f} (n {len(v)}) wall {wall:.1f} s")
    if a.json:
        a.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
