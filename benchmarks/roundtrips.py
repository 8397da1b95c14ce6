"""Round trips across the tables' range (issue: the calibration finds a set the model has): each truth's lab
is the mean of three specimens (seeds 7, 8, 9), calibrated back from an empty folder; the results go into a
validation data file as one part (docs/validation.md is generated from it).  Resumable: finished runs are
reused from --out, so a rerun only computes what is missing.

    .venv/bin/python benchmarks/roundtrips.py --profile smoke --out slt-out/roundtrips \\
        --data docs/data/validation/07-roundtrips-range-smoke.json [--only 1,3]
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from simulated_lab import mean_lab, rock_yaml, simulated_lab  # noqa: E402,F401 (the lab's one home)

from roundtrip import errors_against, parse_micro  # noqa: E402

# sigma_cn / tau_cs MPa, kk, E_c GPa, mu: tau_cs/sigma_cn 0.5-3, kk 1.5-3.5, E_c 5-30 GPa, mu 0.5-2.5
TRUTHS = ("sigma_cn=40,tau_cs=20,kk=1.5,E_c=5,mu=0.5",
          "sigma_cn=30,tau_cs=30,kk=2.5,E_c=15,mu=1.5",
          "sigma_cn=25,tau_cs=50,kk=2,E_c=10,mu=1",
          "sigma_cn=30,tau_cs=90,kk=2,E_c=15,mu=1",
          "sigma_cn=20,tau_cs=30,kk=3.5,E_c=30,mu=2.5",
          "sigma_cn=15,tau_cs=37.5,kk=3,E_c=20,mu=2")
LAB_SEEDS = (7, 8, 9)
CONFINING = (1e6, 6e6)
COLUMNS = ["rock: σcn / τcs MPa, kk, E_c GPa, μ", "E", "ν", "fc", "σ1 (1 MPa)", "σ1 (6 MPa)", "σt",
           "every property met (σt within SIGMA_T_TOL)", "given up / traded", "the truth on seeds 1, 2"]
TOL = {"smoke": (0.10, 0.15), "fast": (0.10, 0.12)}  # (every property, sigma_t): the acceptance


def label(micro: dict) -> str:
    return (f"{micro['sigma_cn'] / 1e6:g} / {micro['tau_cs'] / 1e6:g}, {micro['kk']:g}, {micro['E_c'] / 1e9:g}, "
            f"{micro['mu']:g}")


def one(text: str, name: str, profile: str, out: Path, workers: int, own: bool = True) -> list:
    """Calibrate one truth back; its row of the data file (without the truth's own check unless ``own``)."""
    micro = parse_micro(text)
    lab = simulated_lab(micro, list(LAB_SEEDS), profile, out, list(CONFINING), workers=workers)
    f = rock_yaml(name, micro, lab, out / "rock.yaml", profile=profile, bond_range=0.0)
    t0 = time.monotonic()
    res = subprocess.run([sys.executable, "-m", "slt_cli", "calibrate", str(f), "--out", str(out), "--json",
                          "--workers", str(workers)], capture_output=True, text=True, cwd=ROOT)
    wall = time.monotonic() - t0
    if res.returncode != 0:
        return [label(micro)] + ["—"] * 6 + [f"failed: {res.stderr.strip()[-200:]}", "", ""]
    doc = json.loads(res.stdout)
    tol, tol_t = TOL[profile]
    cells, ok, off = [], True, []
    for name in ("E", "nu", "fc", "triaxial@1MPa", "triaxial@6MPa", "sigma_t"):
        t = doc["targets"].get(name)
        if t is None or t.get("simulated") is None:
            cells.append("—")
            ok = False
            continue
        err = t["error"]
        cells.append(f"{err * 100:+.1f}%".replace("-", "−"))
        ok &= abs(err) <= (tol_t if name == "sigma_t" else tol)
        if t.get("given_up") or t.get("traded"):
            off.append(f"{name}: {t.get('why', '')[:160]}")
    worst = []
    if own:
        mine = simulated_lab(micro, doc["final"]["seeds"], profile, out, list(CONFINING), workers=workers)
        worst = sorted(errors_against(mine, lab).items(), key=lambda kv: -abs(kv[1]))[:2]
    return ([label(micro)] + cells
            + [f"**{'yes' if ok else 'no'}** ({doc['counts']['runs']} runs, {wall:.0f} s)", "; ".join(off) or "—",
               ", ".join(f"{k} {v * 100:+.1f}%" for k, v in worst) or "not run"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", default="smoke", choices=sorted(TOL))
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--data", type=Path, required=True, help="the validation data file to add a part to")
    ap.add_argument("--only", default="", help="1-based truths to run, comma-separated (default: all)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-own", dest="own", action="store_false",
                    help="skip the true set's own runs on the calibration's seeds (the last column; 8 runs a truth)")
    a = ap.parse_args(argv)
    pick = [int(i) for i in a.only.split(",") if i] or range(1, len(TRUTHS) + 1)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=ROOT).stdout.strip()
    tol, tol_t = TOL[a.profile]
    doc = json.loads(a.data.read_text()) if a.data.exists() else {
        "title": f"Round trips across the tables' range at {a.profile}",
        "about": (f"`benchmarks/roundtrips.py --profile {a.profile}`: six truths across τcs/σcn 0.5–3, kk 1.5–3.5, "
                  "E_c 5–30 GPa, μ 0.5–2.5 (table 3's particles otherwise); each lab value the mean of seeds 7, 8, 9; "
                  "calibrated on seeds 1 and 2 from an empty folder (30 runs at most, bond range 0); the runs column's "
                  "seconds are the calibration's wall time. The last column: the true micro set on seeds 1 and 2 "
                  "against the same lab values (its two worst errors)."),
        "columns": [c.replace("SIGMA_T_TOL", f"{tol_t:.0%}") for c in COLUMNS], "parts": []}
    part = {"measured_on": commit, "date": datetime.date.today().isoformat(), "rows": []}
    doc["parts"].append(part)
    for i in pick:
        row = one(TRUTHS[i - 1], f"roundtrip truth {i}", a.profile, a.out / f"truth{i}", a.workers, a.own)
        print(" | ".join(row), flush=True)
        part["rows"].append(row)
        met = sum(r[7].startswith("**yes") for r in part["rows"])
        part["note"] = f"{met} of {len(part['rows'])} meet every property (σt within {tol_t:.0%}, the rest {tol:.0%})"
        a.data.write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
