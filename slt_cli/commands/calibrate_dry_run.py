"""``slt calibrate --dry-run``: the runs a calibration would start and what they would cost.

Only the first stage is known before anything runs: the analytic candidates, each simulated as the
candidates' tests on the first seed.  Those runs are listed with their keys (done or to run).  What
follows depends on the results (the solver's steps), so it is given as bounds from the loop's own rules
(calibrate/loop.py): the best candidate's biaxial tests, at most ``max_iter`` iterations of one set's full
tests, the final set on the other seeds, all within the run budget.  Costs come from the one cost model
(engine/costs.py, as run-plan's dry run): the median of the runs finished in ``--out`` ("measured"),
else the profile's guess ("guessed"); the text says which for each kind.  With an approach at a cheaper
profile (calibrate/approach.py) the candidates are the cheap profile's, and the bounds are the cheap
loop's budget there, then the checks and the final set at the target profile.
"""

from __future__ import annotations

from ..engine import costs
from ..engine.scenes import SCENES
from ..units import fmt_duration
from . import run_plan as rp

# the share of the runs between the bounds that calibrations on record used (docs/decisions.md, cost model)
LIKELY_SHARE = 0.85


def plan(inp, start, settings) -> dict:
    """The dry run's object (SI seconds): candidates' runs, the bounds of what follows, the estimates."""
    from ..calibrate.verify import Verification

    s = settings
    v = Verification(inp, start, s)
    cheap = s.approach_profile()
    if cheap:
        return plan_approach(inp, start, s, v, cheap)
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
    # a set that meets the kept targets mid-search is replicated on the other seeds too (loop.py)
    most = min(s.max_runs, least + iterations * n_full * len(seeds))
    likely = least + round(LIKELY_SHARE * (most - least))
    batch = costs.estimate_seconds(per_set, s.workers)
    after = (costs.estimate_seconds(pack_costs, s.workers) + costs.estimate_seconds(extra, s.workers)
             + costs.estimate_seconds(per_set * (len(seeds) - 1), s.workers))
    start = cand["estimated_seconds"] + after

    def seconds(runs):
        return start + (runs - least) / n_full * batch if n_full else start

    done = sum(r["done"] for r in rp.distinct(rows))
    return {
        **_head(inp, s, seeds, rows),
        "later": {"complete_runs": n_extra, "iteration_runs": n_full, "max_iterations": iterations,
                  "replicate_runs": replicate, "tests": [label for label, _, _ in full]},
        "runs": {"candidates": len(rp.distinct(rows)), "candidates_done": done, "at_least": least,
                 "likely": likely, "at_most": most},
        "packings_to_generate": cand["packings_to_generate"] + len(packs),
        "estimate_s": {"candidates": cand["estimated_seconds"], "at_least": start, "likely": seconds(likely),
                       "at_most": seconds(most)},
        "cost_basis": basis,
    }


def _head(inp, s, seeds, rows) -> dict:
    """What both dry runs say first: the calibration's settings and its candidates' runs."""
    return {"name": inp.name, "profile": s.profile, "seeds": list(seeds), "budget": s.max_runs,
            "max_iter": s.max_iter, "workers": s.workers, "out": str(s.out),
            "candidates": [{"set": r["plan"].split("/")[0], "test": r["plan"].split("/")[1], "kind": r["kind"],
                            "key": r["key"], "done": r["done"], "params": r["params"]} for r in rows]}


def plan_approach(inp, start, s, v, cheap: str) -> dict:
    """The dry run of a calibration that approaches at ``cheap``: its candidates there (aimed at lab / the
    measured bias), then at most the cheap budget there, and at the target profile one set's full tests per
    check (a first one and at most MAX_ROUNDS corrections) and the final set on the other seeds."""
    from ..calibrate import approach as A
    from ..calibrate.levers import targets

    seeds, first = s.seed_list(), s.seed_list()[0]
    tests0, full = v.tests(False), v.tests(True)
    bias = A.start_bias(targets(v.lab, v.names), A.prior_bias(cheap, s.profile), cheap, s.profile,
                        v.gamma_start(cheap))
    cands = [(f"{cheap}:{n}", m) for n, m in v.candidates(cheap, bias)]

    def items(sets, tests, on, profile):
        return [(f"{name}/{label} seed {seed}", v.spec(micro, kind, seed, conf, profile=profile))
                for name, micro in sets for seed in on for label, kind, conf in tests]

    rows = rp.plan_table(items(cands, tests0, (first,), cheap), s.out, s.template_root, s.kinds)
    cand = rp.estimate(rows, s.out, s.workers, s.kinds)
    basis = dict(cand["cost_basis"])
    model = costs.CostModel.from_out_dir(s.out, None if s.kinds is SCENES else s.kinds)

    def per_set(profile, sets):
        got = rp.plan_table(items(sets, full, (first,), profile), s.out, s.template_root, s.kinds)
        out = []
        for r in got:
            c, how = model.run_cost(r["planned"].spec)
            basis.setdefault(f"{r['kind']}/{profile}", {"seconds": c, "from": how})
            out.append(c)
        return out

    cheap_set = per_set(cheap, cands[:1])
    fine_set = per_set(s.profile, v.candidates()[:1])
    n0, n_full = len(rows), len(full)
    replicate = n_full * (len(seeds) - 1)
    cheap_most = max(n0, s.approach_runs)
    checks = min(1 + A.MAX_ROUNDS, max(1, (s.max_runs - replicate) // n_full)) if n_full else 0
    fine_least, fine_most = n_full + replicate, min(s.max_runs, checks * n_full + replicate)
    cheap_iter = costs.estimate_seconds(cheap_set, s.workers)
    fine_iter = costs.estimate_seconds(fine_set, s.workers)
    cheap_sets_most = max(0, cheap_most - n0) / max(1, n_full)
    done = sum(r["done"] for r in rp.distinct(rows))
    return {
        **_head(inp, s, seeds, rows),
        "approach": {"profile": cheap, "budget": s.approach_runs, "runs_at_most": cheap_most,
                     "checks_at_most": checks, "bias": bias.as_dict()["factors"]},
        "later": {"complete_runs": 0, "iteration_runs": n_full, "max_iterations": checks,
                  "replicate_runs": replicate, "tests": [label for label, _, _ in full]},
        "runs": {"candidates": len(rp.distinct(rows)), "candidates_done": done,
                 "at_least": n0 + fine_least, "at_most": cheap_most + fine_most,
                 "at_least_by_profile": {cheap: n0, s.profile: fine_least},
                 "at_most_by_profile": {cheap: cheap_most, s.profile: fine_most}},
        "packings_to_generate": cand["packings_to_generate"],
        "estimate_s": {"candidates": cand["estimated_seconds"],
                       "at_least": cand["estimated_seconds"] + fine_iter * (1 + replicate / max(1, n_full)),
                       "at_most": cand["estimated_seconds"] + cheap_iter * cheap_sets_most
                       + fine_iter * (checks + replicate / max(1, n_full))},
        "cost_basis": basis,
    }


def _render_approach(d: dict) -> list[str]:
    a, runs = d["approach"], d["runs"]
    least, most = runs["at_least_by_profile"], runs["at_most_by_profile"]
    other = ", ".join(map(str, d["seeds"][1:]))
    return [f"then, as the solver decides: the loop at {a['profile']} aiming at lab / the measured bias ("
            + ", ".join(f"{k} x{v:.3g}" for k, v in a["bias"].items()) + f"), up to {most[a['profile']]} "
            f"runs there in all (approach budget {a['budget']}); at {d['profile']}, its final set's "
            f"{', '.join(d['later']['tests'])} on the first seed, checked at most {a['checks_at_most']} times "
            f"(a first check and the correction rounds), and the final set on seed{'s' if len(d['seeds']) > 2 else ''} "
            f"{other} ({d['later']['replicate_runs']} runs)",
            f"runs: at {a['profile']} {least[a['profile']]} to {most[a['profile']]}, at {d['profile']} "
            f"{least[d['profile']]} to {most[d['profile']]} (budget {d['budget']}); "
            f"{d['packings_to_generate']} packings to generate for the candidates"]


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
    basis = ", ".join(f"{k} {v['seconds']:.3g} s ({v['from']})" for k, v in sorted(d["cost_basis"].items()))
    about = f"about {fmt_duration(est['likely'])} ({runs['likely']} runs); " if "likely" in est else ""
    times = (f"estimated time: {about}candidates {fmt_duration(est['candidates'])}; the calibration "
             f"{fmt_duration(est['at_least'])} to {fmt_duration(est['at_most'])} [per run: {basis}]")
    if "approach" in d:
        return "\n".join(out + _render_approach(d) + [times])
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
    out.append(times)
    return "\n".join(out)
