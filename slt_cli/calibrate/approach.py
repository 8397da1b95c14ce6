"""Multi-fidelity calibration: iterate at a cheaper profile with its bias to the target profile applied,
and finish at the target profile.

A smoke run costs about a tenth of a fast one, and smoke specimens differ from fast ones by a bias that
plan C measured run by run (tables/yade/fast; docs/yade-tables.md, "Smoke → fast bias").  So:

  1. approach: the whole loop (``loop.run_loop``) at the cheap profile, aiming at lab / bias (per target,
     bias = target-profile value / cheap-profile value of the same set; ``prior_bias``);
  2. check: the approach's final set runs at the target profile (on the first seed); the pair of the same
     set at both profiles refines the bias of every target there (zero-order space mapping: the cheap
     model, shifted by the pair's ratio, agrees with the target profile at that set);
  3. when the set meets every kept target at the target profile it is replicated on the other seeds
     there; otherwise a correction round runs the cheap loop again from its sets, aiming at the refined
     bias, and its new final set is checked at the target profile (at most ``max_rounds`` rounds);
  4. the set reported is the best one run at the target profile (``Solver.final``), on every seed.

Pure (given the ``evaluate_many`` callbacks), like ``loop.py``; ``verify.py`` runs it on YADE.
"""

from __future__ import annotations

import csv
import gzip
import math
import statistics
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

from .loop import LoopResult, _replicate, run_loop
from .solver import Point, Solver

AUTO = "auto"
NONE = "none"
# the profile an `auto` approach iterates at, per target profile: about 10x cheaper runs each
AUTO_APPROACH = {"fast": "smoke", "paper": "fast"}
MAX_ROUNDS = 3  # correction rounds at most after the first check at the target profile
# the measured pairs of the same sets at two profiles: (cheap, target) -> (cheap results, target results)
PAIR_TABLES = {("smoke", "fast"): ("plans/C/results.csv.gz", "fast/plans/C/results.csv.gz")}
PAIR_KEYS = ("rmin_mm", "ratio", "sigma_cn_MPa", "tau_cs_MPa", "kk", "E_c_GPa", "mu", "seed")
PAIR_COLUMNS = {"fc": "fc_MPa", "E": "E_GPa", "nu": "nu", "sigma_t": "sigma_t_MPa"}


def approach_profile(approach: str | None, profile: str) -> str | None:
    """The cheaper profile to iterate at for ``approach`` (auto, none or a profile), None for none."""
    if approach in (None, NONE):
        return None
    if approach == AUTO:
        return AUTO_APPROACH.get(profile)
    return None if approach == profile else approach


def _rows(path: Path) -> dict:
    with gzip.open(path, "rt") as f:
        return {tuple(r[k] for k in PAIR_KEYS): r for r in csv.DictReader(f) if r.get("status") == "ok"}


def prior_bias(cheap: str, target: str, tables_root: Path | None = None) -> dict:
    """{quantity: (factor, how)}: the median target/cheap ratio over the measured pairs (PAIR_TABLES);
    a quantity no pair measured is absent (factor 1 until the calibration's own pairs refine it)."""
    from ..paths import YADE_TABLES
    files = PAIR_TABLES.get((cheap, target))
    if files is None:
        return {}
    root = Path(tables_root or YADE_TABLES)
    try:
        lo, hi = _rows(root / files[0]), _rows(root / files[1])
    except OSError:
        return {}
    out = {}
    for q, col in PAIR_COLUMNS.items():
        ratios = [float(hi[k][col]) / float(lo[k][col]) for k in lo.keys() & hi.keys()
                  if lo[k].get(col) and hi[k].get(col) and float(lo[k][col]) > 0]
        if ratios:
            out[q] = (statistics.median(ratios), f"median of {len(ratios)} measured pairs {cheap}/{target} "
                                                 f"(tables/yade/{files[1].split('/')[0]}, plan C)")
    return out


@dataclass
class Bias:
    """Per target name, ln(target-profile value / cheap-profile value) and where it came from."""

    ln: dict = field(default_factory=dict)
    how: dict = field(default_factory=dict)
    history: list = field(default_factory=list)  # one {set, bias} per refinement

    def factor(self, name: str) -> float:
        return math.exp(self.ln.get(name, 0.0))

    def as_dict(self) -> dict:
        return {"factors": {k: self.factor(k) for k in self.how}, "how": dict(self.how),
                "history": list(self.history)}


def start_bias(targets, prior: dict, cheap: str, target: str, gamma: float = 0.0) -> Bias:
    """The bias before any pair of this calibration: the measured pairs' (gamma 0), times how the bond
    range ``gamma`` shifts the two profiles apart on the measured map (reach.profile_shift)."""
    from . import reach
    shift = reach.profile_shift(gamma, cheap, target)
    b = Bias()
    for t in targets:
        f = shift.get(t.kind, 1.0)
        moved = f" x {f:.3g} for bond range {gamma:g} (the map's {cheap}/{target} factors)" if f != 1.0 else ""
        if t.name in prior:
            b.ln[t.name] = math.log(prior[t.name][0] * f)
            b.how[t.name] = prior[t.name][1] + moved
        elif moved:
            b.ln[t.name] = math.log(f)
            b.how[t.name] = f"1 (no measured {cheap}/{target} pair yet){moved}"
        else:
            b.how[t.name] = f"1 (no measured {cheap}/{target} pair yet)"
    return b


def retarget(cheap: Solver, fine: Solver, bias: Bias) -> None:
    """The cheap solver aims at lab / bias (the target profile's lab values, as the cheap profile sees them)."""
    labs = {t.name: t.lab for t in fine.targets}
    cheap.targets = [replace(t, lab=labs[t.name] / bias.factor(t.name)) for t in cheap.targets]


def refine(bias: Bias, cheap: Solver, fine: Solver, p: Point, q: Point) -> None:
    """The pair p (cheap) / q (target profile) of one set gives each target's bias there."""
    got = {}
    for tc, tf in zip(cheap.targets, fine.targets):
        rc, rf = cheap.res(p, tc), fine.res(q, tf)
        if rc is None or rf is None:
            continue
        bias.ln[tf.name] = (rf + math.log(tf.lab)) - (rc + math.log(tc.lab))
        bias.how[tf.name] = f"pair {p.name} / {q.name}"
        got[tf.name] = bias.factor(tf.name)
    bias.history.append({"set": q.name, "seeds": list(q.seeds), "bias": got})


def _met_all(s: Solver, p: Point) -> bool:
    return s.complete(p) and all(abs(t.error(p.values[t.name])) <= s.tol for t in s.targets)


def run_approach(cheap: Solver, fine: Solver, bias: Bias, candidates: list, *, cheap_many, fine_many,
                 seeds: tuple, max_iter: int, budget: int, cheap_budget: int, cost_cheap, cost_fine,
                 progress: Callable[[str], None] = lambda m: None, parallel_cheap: int = 1,
                 parallel_fine: int = 1, max_rounds: int = MAX_ROUNDS, prefix: str = "") -> tuple:
    """(LoopResult of the target profile, {"cheap": LoopResult of every cheap round, "log": [...]}).

    ``budget``: runs at the target profile; ``cheap_budget``: runs at the cheap one.  ``prefix`` names the
    cheap sets (the candidates come named with it); a set checked at the target profile is named without it."""
    def fine_name(name: str) -> str:
        return name[len(prefix):] if prefix and name.startswith(prefix) else name

    first = seeds[:1]
    log: list = []
    retarget(cheap, fine, bias)

    def one(many):
        return lambda name, micro, *, base, seeds, full: many([(name, micro, base)], seeds=seeds, full=full)[0]
    cheap_eval, fine_eval = one(cheap_many), one(fine_many)
    # the first approach leaves the runs of one correction round (two iterations and their replicate)
    reserve = 2 * cost_cheap(True, 1) + cost_cheap(True, len(seeds) - 1) if max_rounds else 0
    res = run_loop(cheap, cheap_eval, candidates, seeds=seeds, max_iter=max_iter,
                   budget=max(cheap_budget - reserve, cheap_budget // 2), cost=cost_cheap, progress=progress,
                   parallel=parallel_cheap, evaluate_many=cheap_many, prefix=prefix)
    cheap_log, used_cheap, used, iters = list(res.log), res.runs, 0, res.iterations
    tried: dict = {}
    rounds = 0
    need = cost_fine(True, 1) + cost_fine(True, len(seeds) - 1)
    while True:
        p = res.final
        if p is None or p.failed or p.name in tried:
            why = "the cheap profile found no new set" if p is not None and p.name in tried else "no cheap set"
            log.append({"stage": "stop", "reason": why})
            break
        if used + need > budget:
            log.append({"stage": "stop", "reason": f"run budget ({budget}) at the target profile reached"})
            break
        # with spare workers the check runs on every seed at once (the replicate it needs when it meets)
        on = seeds if parallel_fine >= len(seeds) > 1 else first
        progress(f"{p.name}: checked at the target profile (bias " + ", ".join(
            f"{k} x{bias.factor(k):.3g}" for k in bias.how) + ")")
        q = fine_eval(fine_name(p.name), p.micro, base=None, seeds=on, full=True)
        used += cost_fine(True, len(on))
        fine.add(q)
        tried[p.name] = q.name
        refine(bias, cheap, fine, p, q)
        retarget(cheap, fine, bias)
        fine.given_up = dict(cheap.given_up)
        fine.J = cheap.J.copy()
        log.append({"stage": "check", "set": q.name, "from": p.name, "seeds": list(q.seeds),
                    "bias": dict(bias.history[-1]["bias"]), "failed": q.failed})
        if not q.failed and fine.kept_met(q) and len(q.seeds) < len(seeds):
            progress(f"{q.name} meets every kept target at the target profile on seed {q.seeds[0]}: replicating")
            used += _replicate(fine, fine_eval, q, seeds, cost_fine)
            log.append({"stage": "replicate", "set": q.name, "seeds": list(seeds)})
            refine(bias, cheap, fine, p, q)
            retarget(cheap, fine, bias)
        if not q.failed and fine.kept_met(q) and len(q.seeds) >= len(seeds):
            log.append({"stage": "stop", "reason": "every kept target met at the target profile"})
            break
        if rounds >= max_rounds:
            log.append({"stage": "stop", "reason": f"{max_rounds} correction rounds"})
            break
        rounds += 1
        progress(f"correction round {rounds} at the cheap profile, aiming at the refined bias")
        cheap.radius = 1.0
        res = run_loop(cheap, cheap_eval, [], seeds=seeds, max_iter=max_iter,
                       budget=max(0, cheap_budget - used_cheap), cost=cost_cheap, progress=progress,
                       parallel=parallel_cheap, evaluate_many=cheap_many, prefix=f"{prefix}r{rounds}.")
        cheap_log += res.log
        used_cheap += res.runs
        iters += res.iterations
    fin = fine.final(seeds=len(seeds))
    if fin is not None and not fin.failed and len(fin.seeds) < len(seeds) and used + cost_fine(True, len(seeds) - 1) <= budget:
        used += _replicate(fine, fine_eval, fin, seeds, cost_fine)
        log.append({"stage": "replicate", "set": fin.name, "seeds": list(seeds)})
    fin = fine.final(seeds=len(seeds), by_priority=True)
    converged = fin is not None and len(fin.seeds) >= len(seeds) and _met_all(fine, fin)
    reason = ("converged: every target within the tolerance at the target profile" if converged
              else log[-1].get("reason", "stopped") if log else "stopped")
    return (LoopResult(fin, converged, reason, iters, used, cheap_log + log),
            {"cheap_runs": used_cheap, "rounds": rounds, "log": log})
