"""The simulate-and-solve loop: candidates, solver iterations, seed replicates, within a run budget.

``run_loop`` drives a ``solver.Solver`` with an ``evaluate`` callback that simulates one micro set on some
packing seeds and returns a ``solver.Point`` (``verify.py`` runs YADE; the tests use synthetic models).
The loop is deterministic given the results, so a rerun over cached runs retraces the same sets.

Budget: ``cost(full, n_seeds)`` is the number of runs one evaluation needs (``full``: with the biaxial
tests); an iteration starts only when it and the final set's seed replicates still fit in ``budget``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from . import reach
from .levers import FC_SIGMA_T_AT_GAMMA0, levers, seed_jacobian, targets, to_micro
from .solver import Point, Proposal, Solver, Stop


@dataclass
class LoopResult:
    final: Point | None
    converged: bool
    stop_reason: str
    iterations: int
    runs: int
    log: list = field(default_factory=list)   # one dict per stage/iteration (the levers' path)


Evaluate = Callable[..., Point]  # evaluate(name, micro, *, base, seeds, full) -> Point
EvaluateMany = Callable[..., list]  # evaluate_many([(name, micro, base)], *, seeds, full) -> [Point]: one batch


def _met(solver: Solver, p: Point) -> bool:
    return solver.complete(p) and all(abs(t.error(p.values[t.name])) <= solver.tol for t in solver.targets)


def run_loop(solver: Solver, evaluate: Evaluate, candidates: list[tuple[str, dict]], *, seeds: tuple,
             max_iter: int, budget: int, cost: Callable[[bool, int], int],
             progress: Callable[[str], None] = lambda m: None, parallel: int = 1,
             evaluate_many: EvaluateMany | None = None, prefix: str = "") -> LoopResult:
    """Candidates and iterations run on the first seed; a set that meets the kept targets there (with the
    seed offsets measured so far, ``Solver.seed_offsets``) is replicated on the other seeds before the
    search goes on, and the final set always is: the tolerance is judged on the mean.

    ``parallel`` k > 1 (workers to spare for k sets at once): an iteration runs up to k sets together
    (``Solver.propose_many``: the step at several trust radii) through ``evaluate_many``, so that the wall
    time falls with the workers.  ``prefix`` names the iterations (``{prefix}iter{n}``) when the solver
    already holds another loop's."""
    evaluate_many = evaluate_many or (lambda sets, *, seeds, full: [
        evaluate(name, micro, base=base, seeds=seeds, full=full) for name, micro, base in sets])
    used = 0
    log: list = []
    first = seeds[:1]
    if candidates:  # one batch: the workers take every candidate's runs at once
        for p in evaluate_many([(name, micro, None) for name, micro in candidates], seeds=first, full=False):
            solver.add(p)
            used += cost(False, 1)
    best = solver.best()
    log.append({"stage": "candidates", "sets": [n for n, _ in candidates], "best": best and best.name})
    n, stop = 0, None
    replicate_cost = cost(True, len(seeds) - 1)

    def replicate(p: Point, why: str) -> int:
        """Run p on the other seeds; the runs it took."""
        progress(f"{p.name} {why} on seed {p.seeds[0]}: replicating on seeds "
                 f"{', '.join(map(str, seeds[len(p.seeds):]))}")
        log.append({"stage": "replicate", "set": p.name, "seeds": list(seeds)})
        return _replicate(solver, evaluate, p, seeds, cost)

    while stop is None:
        prop = solver.propose()
        if isinstance(prop, Stop):
            b = solver.best()
            if b is not None and not solver.complete(b) and used + cost(True, 1) - cost(False, 1) <= budget:
                # the stop was judged without some targets (the biaxial tests of a candidate): run them, with
                # spare workers on every seed at once (the replicate it will need if it meets the targets)
                every = parallel >= len(seeds) > len(b.seeds or first) and (
                    used + cost(True, len(seeds)) - cost(False, 1) <= budget)
                on = seeds if every else (b.seeds or first)
                progress(f"{b.name}: running its biaxial tests before deciding"
                         + (f" (and its other seeds, on spare workers)" if every else ""))
                used += cost(True, len(on)) - cost(False, 1)
                _refresh(solver, b, evaluate(b.name, b.micro, base=b.base, seeds=on, full=True))
                log.append({"stage": "complete", "set": b.name, **({"seeds": list(seeds)} if every else {})})
                continue
            fin = solver.final()
            if (prop.reason.startswith("converged") and fin is not None and len(fin.seeds) < len(seeds)
                    and used + replicate_cost <= budget):
                used += replicate(fin, "meets every target")
                continue
            stop = prop.reason
            log.append({"stage": "stop", "reason": stop, **_analysis(prop.analysis)})
            break
        if solver.kept_met(prop.base) and len(prop.base.seeds) < len(seeds) and used + replicate_cost <= budget:
            # a set meeting every kept target on one seed: known on the mean before the search goes on
            used += replicate(prop.base, "meets every kept target")
            continue
        step_cost = cost(True, 1) + replicate_cost
        if n >= max_iter:
            stop = f"max_iter ({max_iter}) iterations without meeting every target"
        elif used + step_cost > budget:
            stop = (f"run budget ({budget}) reached: {used} runs used, the next iteration needs {cost(True, 1)}"
                    + (f" and the final set's other seeds {replicate_cost}" if replicate_cost else ""))
        if stop:
            log.append({"stage": "stop", "reason": stop, **_analysis(prop.analysis)})
            break
        n += 1
        k, run_seeds = _spread(parallel, len(seeds), lambda k, ns: used + k * cost(True, ns) + (
            0 if ns == len(seeds) else replicate_cost) <= budget)
        k = k if prop.probe is None else 1
        props = solver.propose_many(k) if k > 1 else [prop]
        if isinstance(props, Stop):  # cannot happen after prop (same state); kept for safety
            props = [prop]
        sets = []
        for j, pr in enumerate(props):
            micro = to_micro(pr.x, solver.levers, pr.base.micro)
            name = f"{prefix}iter{n}" + (f".{j + 1}" if j else "")
            progress(_describe(f"iteration {n}" + (f" set {j + 1} (radius x{pr.radius_factor:g})" if j else ""),
                               micro, pr))
            sets.append((name, micro, pr.base.name))
        points = evaluate_many(sets, seeds=seeds[:run_seeds], full=True)
        used += len(points) * cost(True, run_seeds)
        if len(points) == 1:
            solver.add(points[0])
        else:
            solver.add_many(points, [pr.radius_factor for pr in props])
        for p, pr, (_, micro, _) in zip(points, props, sets):
            log.append({"stage": f"iteration {n}", "set": p.name, "from": pr.base.name, "micro": micro,
                        "failed": p.failed, "radius": solver.radius,
                        "predicted": pr.predicted, **_analysis(pr.analysis)})
    fin, used = _finish(solver, evaluate, seeds, used, budget, cost, replicate)
    converged = fin is not None and _met(solver, fin)
    if converged:
        stop = "converged: every target within the tolerance" + (
            f" on the mean of seeds {', '.join(map(str, fin.seeds))}" if len(fin.seeds) > 1 else "")
    return LoopResult(fin, converged, stop, n, used, log)


def _spread(slots: int, n_seeds: int, fits: Callable[[int, int], bool]) -> tuple[int, int]:
    """(sets, seeds each) of one iteration on ``slots`` spare set-runs (workers / runs of one set on one
    seed): every seed at once when the slots hold them (a set that meets the targets then needs no
    replicate stage), the slots left for more step lengths; within the budget (``fits(sets, seeds)``).
    One slot: one set on the first seed, the sequential loop."""
    if slots >= n_seeds > 1:
        k = slots // n_seeds
        while k >= 1:
            if fits(k, n_seeds):
                return k, n_seeds
            k -= 1
    k = max(1, min(slots, 4))
    while k > 1 and not fits(k, 1):
        k -= 1
    return k, 1


def _finish(solver: Solver, evaluate: Evaluate, seeds: tuple, used: int, budget: int, cost,
            replicate: Callable[[Point, str], int]) -> tuple[Point | None, int]:
    """After the search: the best set completed and run on every seed, a last replicate with the runs
    left, then the set to report (by priority); (it, the runs used)."""
    replicate_cost = cost(True, len(seeds) - 1)
    fin = solver.final()
    if fin is not None and not solver.complete(fin):  # e.g. max_iter 0: the biaxial tests still belong to it
        used += cost(True, 1) - cost(False, 1)
        _refresh(solver, fin, evaluate(fin.name, fin.micro, base=fin.base, seeds=fin.seeds or seeds[:1],
                                       full=True))
    on_mean = any(len(p.seeds) >= len(seeds) and solver.complete(p) for p in solver.points)
    if (fin is not None and not fin.failed and len(fin.seeds) < len(seeds)
            and (used + replicate_cost <= budget or not on_mean)):
        used += replicate(fin, "is the best set")
    fin = solver.final(seeds=len(seeds))
    other = last_chance(solver, seeds)
    if fin is not None and not solver.kept_met(fin) and other is not None and used + replicate_cost <= budget:
        # runs left that no iteration fits, and the final set misses a kept target: the best set known on
        # one seed only gets its mean, since one-seed sets are ranked with other sets' seed offsets,
        # which do not hold from set to set at smoke
        used += replicate(other, "is the best set not yet run on every seed (the budget's last runs)")
    return solver.final(seeds=len(seeds), by_priority=True), used


def last_chance(solver: Solver, seeds: tuple) -> Point | None:
    """The complete set not yet run on every seed that ranks best on its own seed's values, or None.

    Without the seed offsets: they ranked the final set first, and this is the hedge for when the
    offsets of the sets replicated so far do not hold for the others."""
    pool = [p for p in solver.points if solver.complete(p) and len(p.seeds) < len(seeds)]
    return min(pool, key=lambda p: solver.rank(p, offsets={})) if pool else None


def _replicate(solver: Solver, evaluate: Evaluate, p: Point, seeds: tuple, cost) -> int:
    extra = len(seeds) - len(p.seeds)
    _refresh(solver, p, evaluate(p.name, p.micro, base=p.base, seeds=seeds, full=True))
    return cost(True, extra)


def _refresh(solver: Solver, p: Point, q: Point) -> None:
    """Replace ``p``'s results by ``q``'s (more tests or more seeds of the same set)."""
    p.values, p.spread, p.seeds, p.failed, p.per_seed = q.values, q.spread, q.seeds, q.failed, q.per_seed


def _analysis(an) -> dict:
    if an is None:
        return {}
    out = {"given_up": dict(an.given_up)}
    if an.bond_range_freed:
        out["bond_range_freed"] = an.bond_range_freed
    return out


def _describe(what: str, micro: dict, prop: Proposal) -> str:
    g = f", gamma {micro['bond_range']:.3g}" if micro.get("bond_range") else ""
    return (f"{what} from {prop.base.name}: sigma_cn {micro['sigma_cn'] / 1e6:.2f} MPa, "
            f"tau_cs {micro['tau_cs'] / 1e6:.2f} MPa, E_c {micro['E_c'] / 1e9:.3f} GPa, kk {micro['kk']:.3g}, "
            f"mu {micro['mu']:.3g}{g}")


def make_solver(lab: dict, names: tuple[str, ...], start: dict, coefs: dict, tolerance: float, *,
                bond_range, kk_free: bool = True, tables=None, gamma_hi: float | None = None,
                profile: str | None = None) -> Solver:
    """The solver for one calibration: targets in priority order, levers, the SLT-seeded Jacobian.

    ``bond_range``: 0 or a value (held fixed), or "auto" (a lever, frozen at 0 until sigma_t or fc is
    out of reach without it).  ``profile``: the model's measured fc and sigma_t against the strength ratio
    at that profile (reach.ratio_relation) seed the ratio's entries and set the ratio from the lab's
    fc/sigma_t (Solver._ratio_move), at gamma 0; None: table 7's slopes alone.
    """
    tgts = targets(lab, names)
    auto = bond_range == "auto"
    active = levers(start, triaxial=any(t.kind in ("triaxial", "c", "phi") for t in tgts), kk_free=kk_free,
                    bond_range=auto, **({} if gamma_hi is None else {"gamma_hi": gamma_hi}))
    started = auto and start.get("bond_range", 0.0) > 0  # the candidates start at auto_bond_range(lab)
    at_gamma0 = not started and (auto or not bond_range) and not start.get("bond_range", 0.0)
    relation = reach.ratio_relation(profile) if profile and at_gamma0 else None
    J0 = seed_jacobian(start, tgts, active, coefs, tables, relation)
    s = Solver(tgts, active, J0, tolerance, frozen={"bond_range"} if auto and not started else set(),
               relation=relation)
    if started:
        s.events.append(f"bond range started at {start['bond_range']:g}: the lab's fc/sigma_t "
                        f"{lab['fc'] / lab['sigma_t']:.3g} is beyond the {FC_SIGMA_T_AT_GAMMA0:g} the model "
                        f"reaches at gamma 0; the measured map (docs/strength-ratio.md) reaches it there")
    return s
