"""``slt calibrate --dry-run``: the runs a calibration would start and what they would cost.

Only the first stage is known before anything runs: the analytic candidates, each simulated as the
candidates' tests on the first seed.  Those runs are listed with their keys (done or to run).  What
follows depends on the results (the solver's steps), so it is given as bounds from the loop's own rules
(calibrate/loop.py): the best candidate's biaxial tests, at most ``max_iter`` iterations of one set's full
tests, the final set on the other seeds, all within the run budget.  Costs come from the one cost model
(engine/costs.py, as run-plan's dry run): the median of the runs finished in ``--out`` ("measured"),
else the profile's guess ("guessed"); the text says which for each kind.
"""

from __future__ import annotations

from ..engine import costs
from ..engine.scenes import SCENES
from ..units import fmt_duration
from . import run_plan as rp


def plan(inp, start, settings) -> dict:
    """The dry run's object (SI seconds): candidates' runs, the bounds of what follows, the estimates."""
    from ..calibrate.verify import Verification

    s = settings
    v = Verification(inp, start, s)
    seeds = s.seed_list()
    first = seeds[0]
    cands = v.candidates()
    tests0, full = v.tests(False), v.tests(True)

    def items(sets, tests, on):
        return [(f"{name}/{label} seed {seed}", v.spec(micro, kind, seed, conf))
                for name, micro in sets for seed in on for label, kind, conf in tests]

    rows = rp.plan_table(items(cands, tests0, (first,)), s.out, s.template_root, s.kinds)
    model = costs.CostModel.from_out_dir(s.out, None if s.kinds is SCENES else s.kinds)
    cand = rp.estimate(rows, s.out, s.workers, s.kinds)
    basis = dict(cand["cost_basis"])
    # the later runs, as the first candidate's: one set's full tests on every seed (costs per run, scaled
    # by its size as run-plan's dry run does; their packings beyond the candidates')
    later = rp.plan_table(items(cands[:1], full, seeds), s.out, s.template_root, s.kinds)

    def run_cost(row):
        c, how = model.run_cost(row["planned"].spec)
        basis.setdefault(f"{row['kind']}/{s.profile}", {"seconds": c, "from": how})
        return c

    on_first = [r for r in later if r["planned"].spec["seed"] == first]
    per_set = [run_cost(r) for r in on_first]
    labels0 = {f"{name}/{label} seed {first}" for name, _ in cands[:1] for label, _, _ in tests0}
    extra = [run_cost(r) for r in on_first if r["plan"] not in labels0]
    known = {r["packing_key"] for r in rows}
    packs = {r["packing_key"]: r for r in later
             if r["packing_key"] and r["packing_key"] not in known and not r["packing_done"]}
    pack_costs = [model.packing_cost(r["packing_spec"], s.profile)[0] for r in packs.values()]

    n0, n_full, n_extra = len(rows), len(full), len(extra)
    replicate = n_full * (len(seeds) - 1)
    least = n0 + n_extra + replicate  # the candidates already meet every target
    # an iteration starts only when it and the final set's other seeds fit in what is left (loop.py)
    iterations = min(s.max_iter, max(0, s.max_runs - n0 - replicate) // n_full) if n_full else 0
    most = min(s.max_runs, least + iterations * n_full)
    batch = costs.estimate_seconds(per_set, s.workers)
    after = (costs.estimate_seconds(pack_costs, s.workers) + costs.estimate_seconds(extra, s.workers)
             + costs.estimate_seconds(per_set * (len(seeds) - 1), s.workers))
    done = sum(r["done"] for r in rp.distinct(rows))
    return {
        "name": inp.name, "profile": s.profile, "seeds": list(seeds), "budget": s.max_runs,
        "max_iter": s.max_iter, "workers": s.workers, "out": str(s.out),
        "candidates": [{"set": r["plan"].split("/")[0], "test": r["plan"].split("/")[1], "kind": r["kind"],
                        "key": r["key"], "done": r["done"], "params": r["params"]} for r in rows],
        "later": {"complete_runs": n_extra, "iteration_runs": n_full, "max_iterations": iterations,
                  "replicate_runs": replicate, "tests": [label for label, _, _ in full]},
        "runs": {"candidates": len(rp.distinct(rows)), "candidates_done": done, "at_least": least,
                 "at_most": most},
        "packings_to_generate": cand["packings_to_generate"] + len(packs),
        "estimate_s": {"candidates": cand["estimated_seconds"], "at_least": cand["estimated_seconds"] + after,
                       "at_most": cand["estimated_seconds"] + after + iterations * batch},
        "cost_basis": basis,
    }


def render(d: dict) -> str:
    """The dry run for a person: the candidates' runs one per line, then the bounds and the time."""
    later, runs, est = d["later"], d["runs"], d["estimate_s"]
    seeds = ", ".join(map(str, d["seeds"]))
    out = [f"calibrate {d['name']} (profile {d['profile']}, seeds {seeds}, budget {d['budget']} runs, "
           f"{d['workers']} worker{'s' if d['workers'] > 1 else ''}) -> {d['out']}",
           f"first, the analytic candidates: {runs['candidates']} runs, {runs['candidates_done']} done, "
           f"{runs['candidates'] - runs['candidates_done']} to run"]
    for c in d["candidates"]:
        out.append(f"  {c['set']:10s} {c['test']:18s} {c['key']}  {'done' if c['done'] else 'to run'}")
    other = ", ".join(map(str, d["seeds"][1:]))
    then = [f"the best candidate's missing tests ({later['complete_runs']} runs)"] if later["complete_runs"] else []
    then.append(f"up to {later['max_iterations']} iterations of {later['iteration_runs']} runs each "
                f"({', '.join(later['tests'])}, on the first seed; a set meeting every kept target there is "
                f"replicated on the other seeds)")
    if later["replicate_runs"]:
        then.append(f"the final set on seed{'s' if len(d['seeds']) > 2 else ''} {other} "
                    f"({later['replicate_runs']} runs)")
    out.append("then, as the solver decides: " + "; ".join(then))
    out.append(f"runs: {runs['at_least']} at least, {runs['at_most']} at most (budget {d['budget']}, "
               f"max_iter {d['max_iter']}); {d['packings_to_generate']} packings to generate")
    basis = ", ".join(f"{k} {v['seconds']:.3g} s ({v['from']})" for k, v in sorted(d["cost_basis"].items()))
    out.append(f"estimated time: candidates {fmt_duration(est['candidates'])}; the calibration "
               f"{fmt_duration(est['at_least'])} to {fmt_duration(est['at_most'])} [per run: {basis}]")
    return "\n".join(out)
