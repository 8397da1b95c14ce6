"""`make bench`, part (b): every plan's cost at a profile extrapolated from the measured runs.

The cost model is slt's own (slt_cli/engine/costs.py: N·L/Rmin for tests, a power law in N for
packings, packings first then tests on the workers); this module picks the reference runs from
DIR/measurements.json and checks the scaling on the kinds measured at two profiles.
"""

from __future__ import annotations

from slt_cli.engine import costs

KINDS = ("tension", "brazilian", "ucs", "ucs-elastic", "shear", "biaxial")
# loading of the kinds that need one (plan G's middle normal stress; a low confinement)
LOADING = costs.REFERENCE_LOADING


def kind_spec(label: str, profile: str, seed: int = 1, rate_factor: float = 1.0) -> dict:
    from slt_cli.engine import scenes

    kind = "ucs" if label == "ucs-elastic" else label
    loading = dict(LOADING.get(kind, {}))
    if label == "ucs-elastic":
        loading["elastic_only"] = 1.0
    numerics = {"rate_factor": rate_factor} if rate_factor != 1.0 else None
    return scenes.test_spec(kind, loading=loading, profile=profile, seed=seed, numerics=numerics)


def units_of(spec: dict) -> float:
    return costs.run_units(spec)


def cost_of(rec: dict) -> tuple[float | None, str]:
    """CPU time if we measured it (robust on a shared machine), else the script's wall time."""
    if rec.get("cpu_s"):
        return rec["cpu_s"], "cpu"
    if rec.get("wall_script_s"):
        return rec["wall_script_s"], "wall"
    return None, "none"


def extrapolate_plans(data: dict, workers: int, profile: str = "fast") -> dict:
    from slt_cli.engine import genesis, runner
    from slt_cli.plans import definitions

    runs = data["runs"]
    refs = {}
    # a kind without an ok run at `profile` falls back to its smoke run, scaled by the same law and
    # corrected by the median measured/predicted ratio of the model check (section 2 of the doc)
    checks = sorted(c["ratio"] for c in model_check(data))
    correction = checks[len(checks) // 2] if checks else 1.0
    for prof in (profile, "smoke"):
        for label, keys in data.get("kinds", {}).get(prof, {}).items():
            rec = runs.get(keys["run"])
            if label == "ucs-elastic" or rec is None or rec.get("status") != "ok":
                continue
            cost, basis = cost_of(rec)
            if cost is None or rec["kind"] in refs:
                continue
            factor = 1.0 if prof == profile else correction
            refs[rec["kind"]] = {"cost": cost * factor, "basis": basis if prof == profile else
                                 f"{basis}, from the {prof} run ({cost:.1f} s) x {factor:.2f}",
                                 "units": units_of(kind_spec(label, prof)), "label": label,
                                 "profile": prof}
            # what the reference kind costs at `profile` (equal to `cost` when measured there)
            profile_units = units_of(kind_spec(label, profile))
            refs[rec["kind"]]["profile_units"] = profile_units
            refs[rec["kind"]]["profile_cost"] = costs.scaled_cost(
                refs[rec["kind"]]["cost"], refs[rec["kind"]]["units"], profile_units)
    pack_points = [(r["n_disks"], cost_of(r)[0]) for r in runs.values()
                   if r.get("kind") == "packing" and r.get("status") == "ok" and r.get("n_disks")
                   and cost_of(r)[0]]
    law = costs.power_law(pack_points) if pack_points else None
    plans = []
    all_runs: dict[str, float] = {}
    all_packs: dict[str, float] = {}
    for name in definitions.PLAN_NAMES:
        items = definitions.expand(name, profile=profile)
        seen: dict[str, float | None] = {}
        packs: dict[str, float | None] = {}
        kinds: dict[str, int] = {}
        disks = []
        for _, spec in items:
            planned = runner.plan_run(spec)
            if planned.key in seen:
                continue
            kinds[spec["kind"]] = kinds.get(spec["kind"], 0) + 1
            ref = refs.get(spec["kind"])
            seen[planned.key] = (costs.scaled_cost(ref["cost"], ref["units"], units_of(spec))
                                 if ref else None)
            disks.append(units_of(spec))
            if planned.packing is not None and planned.packing.key not in packs:
                ps = planned.packing.spec
                n = genesis.estimate_disks(ps["width"], ps["height"], ps["rmin"], ps["ratio"], ps["porosity"])
                packs[planned.packing.key] = costs.power_law_cost(*law, n) if law else None
        known = [c for c in seen.values() if c is not None]
        pknown = [c for c in packs.values() if c is not None]
        complete = len(known) == len(seen) and len(pknown) == len(packs)
        all_runs.update({k: v for k, v in seen.items() if v is not None})
        all_packs.update({k: v for k, v in packs.items() if v is not None})
        ref_units = [refs[k]["profile_units"] for k in kinds if k in refs]
        plans.append({
            "plan": name, "kinds": kinds, "runs": len(seen), "packings": len(packs),
            "tests_s": sum(known) if known else None, "packings_s": sum(pknown) if pknown else None,
            "estimate_s": costs.plan_seconds(known, pknown, workers) if complete else None,
            "naive_s": (sum(refs[k]["profile_cost"] * n for k, n in kinds.items()) / workers
                        if all(k in refs for k in kinds) else None),
            "max_units_ratio": (max(disks) / min(ref_units)) if ref_units and disks else None,
            "complete": complete,
        })
    total = (costs.plan_seconds(list(all_runs.values()), list(all_packs.values()), workers)
             if all(p["complete"] for p in plans) else None)
    return {"profile": profile, "workers": workers, "refs": refs, "packing_law": law,
            "packing_points": pack_points, "plans": plans, "total_s": total,
            "total_runs": len(all_runs), "total_packings": len(all_packs)}


def model_check(data: dict) -> list[dict]:
    """The scaling law tested on what we have: fast runs predicted from smoke runs of the same kind."""
    out = []
    kinds = data.get("kinds", {})
    for label in KINDS:
        s = kinds.get("smoke", {}).get(label)
        f = kinds.get("fast", {}).get(label)
        if not s or not f or label == "ucs-elastic":
            continue
        rs, rf = data["runs"].get(s["run"]), data["runs"].get(f["run"])
        if not rs or not rf or rs.get("status") != "ok" or rf.get("status") != "ok":
            continue  # a failed run stopped early or ran to a step limit: not a cost of the test
        cs, bs = cost_of(rs)
        cf, bf = cost_of(rf)
        if cs is None or cf is None or bs != bf:
            continue
        pred = costs.scaled_cost(cs, units_of(kind_spec(label, "smoke")), units_of(kind_spec(label, "fast")))
        out.append({"kind": label, "smoke_s": cs, "predicted_fast_s": pred, "measured_fast_s": cf,
                    "basis": bs, "ratio": cf / pred})
    return out
