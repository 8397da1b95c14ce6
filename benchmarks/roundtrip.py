"""Round trip: a rock whose lab values slt simulated itself (known micro-parameters, packing seeds other
than the calibration's), calibrated back.  Every property should come back within the tolerance.

    .venv/bin/python benchmarks/roundtrip.py --micro sigma_cn=40,tau_cs=28,kk=1.6,E_c=20,mu=0.6 \\
        --seed 7 --profile smoke --out /tmp/rt [--confining 1,6] [-- extra slt calibrate options]

``--seed 7,8,9`` takes each lab value as the mean over those specimens, as a lab averages its specimens:
one smoke specimen scatters by ~10 % in fc and sigma_t, and a lab set from one specimen can be a combination
(e.g. its 1 MPa peak against its UCS) that the model's mean on other seeds does not have.

Stresses in MPa, E_c in GPa, rmin in mm (as in the YAML).  Prints the calibration's summary and the
micro-parameters found against the truth.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from slt_cli.engine import runner, scenes  # noqa: E402
from slt_cli.engine.parse import macro_properties  # noqa: E402

SCALE = {"sigma_cn": 1e6, "tau_cs": 1e6, "E_c": 1e9, "rmin": 1e-3}
DEFAULT = {"rmin": 0.2e-3, "ratio": 2.0, "sigma_cn": 40e6, "tau_cs": 80e6, "kk": 2.0, "E_c": 15e9, "mu": 1.7}


def parse_micro(text: str) -> dict:
    micro = dict(DEFAULT)
    for part in filter(None, text.split(",")):
        k, v = part.split("=")
        micro[k.strip()] = float(v) * SCALE.get(k.strip(), 1.0)
    return micro


def run_test(micro: dict, kind: str, confining: float, seed: int, profile: str, out, timeout=None):
    """One lab test of ``micro`` (a biaxial one at ``confining``) through the runner: (RunResult, its macro
    properties, or None when the run failed).  A finished run is found by its key, never rerun."""
    spec = scenes.test_spec(kind, micro, {"confining": confining} if kind == "biaxial" else {}, profile=profile,
                            seed=seed)
    res = runner.run_one(spec, out, timeout=timeout)
    return res, (macro_properties(res.path) if res.ok else None)


def mean_lab(labs: list[dict]) -> dict:
    """The mean of several lab-value dicts (sigma_t, fc, E, nu and the triaxial peaks), as a lab averages
    its specimens."""
    mean = {k: sum(x[k] for x in labs) / len(labs) for k in ("sigma_t", "fc", "E", "nu")}
    mean["triaxial"] = [{"confining": t["confining"], "peak": sum(x["triaxial"][i]["peak"] for x in labs)
                         / len(labs)} for i, t in enumerate(labs[0]["triaxial"])]
    return mean


def simulated_lab(micro: dict, seed, profile: str, out, confinings=(1e6, 6e6), timeout=None, workers=1) -> dict:
    """The lab values (SI) the engine gives for ``micro`` on packing ``seed`` (or the mean over several
    seeds), its runs ``workers`` at a time."""
    seeds = [seed] if isinstance(seed, int) else list(seed)
    m = {k: micro[k] for k in DEFAULT}
    if micro.get("bond_range"):
        m["bond_range"] = micro["bond_range"]
    jobs = [(s, kind, conf) for s in seeds
            for kind, conf in [("brazilian", 0.0), ("ucs", 0.0)] + [("biaxial", c) for c in confinings]]

    def run(job):
        s, kind, conf = job
        res, macro = run_test(m, kind, conf, s, profile, out, timeout)
        if macro is None:
            raise SystemExit(f"roundtrip: the {kind} run of the rock failed: {res.reason} (log {res.log})")
        return macro

    with ThreadPoolExecutor(workers) as pool:
        got = dict(zip(jobs, pool.map(run, jobs)))
    labs = [{"sigma_t": got[(s, "brazilian", 0.0)]["sigma_t"],
             **{k: got[(s, "ucs", 0.0)][k] for k in ("fc", "E", "nu")},
             "triaxial": [{"confining": c, "peak": got[(s, "biaxial", c)]["sigma1_peak"]} for c in confinings]}
            for s in seeds]
    return labs[0] if len(labs) == 1 else mean_lab(labs)


def rock_yaml(name: str, micro: dict, lab: dict, path: Path, **options) -> Path:
    doc = {"name": name,
           "lab": {"brazilian_tensile_strength": f"{lab['sigma_t'] / 1e6!r} MPa", "ucs": f"{lab['fc'] / 1e6!r} MPa",
                   "youngs_modulus": f"{lab['E'] / 1e9!r} GPa", "poisson_ratio": lab["nu"],
                   "triaxial": [{"confining": f"{t['confining'] / 1e6:g} MPa", "peak": f"{t['peak'] / 1e6!r} MPa"}
                                for t in lab["triaxial"]]},
           "particles": {"rmin": f"{micro['rmin'] * 1e3:g} mm", "ratio": micro["ratio"]},
           "options": options}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1))  # JSON is YAML
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--micro", default="")
    ap.add_argument("--seed", default="7", help="the rock's packing seed, or seeds (comma-separated: the lab "
                    "values are their mean); the calibration's are others")
    ap.add_argument("--profile", default="smoke")
    ap.add_argument("--confining", default="1,6", help="MPa, comma-separated; empty for none")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=2, help="the lab runs at a time")
    ap.add_argument("--truth-check", action="store_true", help="also run the true micro set on the "
                    "calibration's seeds: how close the truth itself comes to the lab values")
    ap.add_argument("rest", nargs="*", help="options passed on to slt calibrate (after --)")
    a = ap.parse_args(argv)
    micro = parse_micro(a.micro)
    conf = [float(c) * 1e6 for c in a.confining.split(",") if c.strip()]
    seeds = [int(x) for x in a.seed.split(",")]
    lab = simulated_lab(micro, seeds[0] if len(seeds) == 1 else seeds, a.profile, a.out, conf,
                        workers=a.workers)
    f = rock_yaml(f"roundtrip seed {a.seed}", micro, lab, a.out / "rock.yaml", profile=a.profile,
                  bond_range=micro.get("bond_range", 0.0))
    from click.testing import CliRunner

    from slt_cli.cli import cli
    res = CliRunner().invoke(cli, ["calibrate", str(f), "--out", str(a.out), "--json", *a.rest])
    if res.exit_code != 0:
        print(res.output)
        return res.exit_code
    doc = json.loads(res.stdout)
    fin = doc["final"]["micro"]
    print(f"converged {doc['converged']}: {doc['stop_reason']}; runs {doc['counts']['runs']}")
    for name, t in doc["targets"].items():
        print(f"  {name:16s} lab {t['lab']:.4g} sim {t['simulated']:.4g} error {t['error'] * 100:+.1f}% "
              f"met {t['met']}")
    for k in ("sigma_cn", "tau_cs", "kk", "E_c", "mu", "bond_range"):
        print(f"  {k:10s} truth {micro.get(k, 0.0):.4g} found {fin.get(k, 0.0):.4g}")
    if a.truth_check:
        own = simulated_lab(micro, doc["final"]["seeds"], a.profile, a.out, conf, workers=a.workers)
        errs = errors_against(own, lab)
        print(f"  the truth on seeds {', '.join(map(str, doc['final']['seeds']))}: "
              + ", ".join(f"{k} {v * 100:+.1f}%" for k, v in errs.items())
              + f"; all within 10%: {all(abs(v) <= 0.10 for v in errs.values())}")
    return 0


def errors_against(sim: dict, lab: dict) -> dict:
    """{target name: sim/lab - 1} for two lab-value dicts (simulated_lab's form), named as the report's."""
    out = {k: sim[k] / lab[k] - 1.0 for k in ("E", "nu", "fc") if k in lab}
    for s, t in zip(sim["triaxial"], lab["triaxial"]):
        out[f"triaxial@{t['confining'] / 1e6:g}MPa"] = s["peak"] / t["peak"] - 1.0
    if "sigma_t" in lab:
        out["sigma_t"] = sim["sigma_t"] / lab["sigma_t"] - 1.0
    return out


if __name__ == "__main__":
    raise SystemExit(main())
