"""``slt run-plan SPEC``: run the paper's numerical plans (A–I, BR) on a pool of YADE workers.

Thin driver: the plans helper's ``definitions.expand`` says which runs, the runner runs
one, the executor runs many.  A finished run is never recomputed, so rerunning the same
command after a failure or an interruption resumes where it stopped.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import click

from ..options import (ensure_folder, executor_options, json_option, kinds_of, out_option, profile_option,
                       seed_option, timeout_option, workers_option)

from ..engine import runner
from ..engine.scenes import SCENES
from ..engine.profile import YadeProfile
from ..errors import Interrupted, RunError
from ..engine import costs
from ..engine.executor import check_yade, describe, execute
from ..plans import definitions, results
from ..units import fmt_duration



def expand_spec(spec_str: str, profile: str, seed: int) -> list[tuple[str, dict]]:
    """(plan, spec) for every run of SPEC, from slt_cli.plans.definitions.expand."""
    return [(str(plan), spec) for plan, spec in definitions.expand(spec_str, profile=profile, seed=seed)]


def _consolidator():
    """The table writer after a plan ran (a seam: tests of made-up plans turn it off)."""
    return results.consolidate


def _params(spec: dict) -> dict:
    return {k: v for k, v in spec.items() if k != "kind"}


def plan_table(items, out_dir: Path, template_root=None, kinds=SCENES, adopt: bool = False) -> list[dict]:
    """One row per run: plan, key, kind, params, done, what the estimate needs, and the planned run
    (planned once here, then handed to the executor).  ``adopt``: a run done under its legacy key is
    renamed to its key (engine/adoption.py); a dry run only counts it done."""
    rows = []
    for plan, spec in items:
        planned = runner.plan_run(spec, template_root, kinds)
        rows.append({"plan": plan, "key": planned.key, "kind": planned.kind,
                     "params": _params(planned.spec),
                     "done": runner.is_done(planned, out_dir, adopt=adopt),
                     "profile": spec.get("profile"),
                     "packing_key": planned.packing.key if planned.packing else None,
                     "packing_done": (planned.packing is None
                                      or runner.is_done(planned.packing, out_dir)),
                     "packing_spec": planned.packing.spec if planned.packing else None,
                     "planned": planned})
    return rows


def distinct(rows: list[dict]) -> list[dict]:
    """One row per run key: plans share runs (the same spec in two plans is one run)."""
    return list({r["key"]: r for r in rows}.values())


def estimate(rows: list[dict], out_dir: Path, workers: int, kinds=SCENES) -> dict:
    """Wall time of the runs not done yet on `workers` workers; cost_basis: per kind/profile the mean
    seconds of a run and where they come from (costs.CostModel.run_cost: scaled per run)."""
    model = costs.CostModel.from_out_dir(out_dir, None if kinds is SCENES else kinds)
    run_costs, per_kind = [], {}
    for r in distinct(rows):
        if not r["done"]:
            c, how = model.run_cost(r["planned"].spec)
            run_costs.append(c)
            per_kind.setdefault(f"{r['kind']}/{r['profile']}", ([], how))[0].append(c)
    basis = {k: {"seconds": sum(cs) / len(cs), "from": how + (" (mean)" if len(set(cs)) > 1 else "")}
             for k, (cs, how) in per_kind.items()}
    packs = {r["packing_key"]: r for r in rows if r["packing_key"] and not r["packing_done"]}
    pack_costs, per_profile = [], {}
    for r in packs.values():
        c, how = model.packing_cost(r["packing_spec"], r["profile"])
        pack_costs.append(c)
        per_profile.setdefault(r["profile"], ([], how))[0].append(c)
    for profile, (cs, how) in per_profile.items():
        basis[f"packing/{profile}"] = {"seconds": sum(cs) / len(cs), "from": how + (" (mean)" if len(set(cs)) > 1 else "")}
    # Packings are built first, then the tests: two phases, each spread over the workers.
    seconds = costs.plan_seconds(run_costs, pack_costs, workers)
    # estimate_s: the name issue 11 asks for; estimated_seconds kept for the scripts that read it
    return {"estimated_seconds": seconds, "estimate_s": seconds, "packings_to_generate": len(packs),
            "cost_basis": basis}


def _print_dry_run(spec_str, rows, est, workers, out_dir):
    by_plan: dict[str, Counter] = {}
    for r in rows:
        c = by_plan.setdefault(r["plan"], Counter())
        c["runs"] += 1
        c["done"] += r["done"]
    for plan, c in by_plan.items():
        click.echo(f"plan {plan}: {c['runs']} runs, {c['done']} done, {c['runs'] - c['done']} to run")
    runs = distinct(rows)
    done = sum(r["done"] for r in runs)
    shared = f" ({len(rows)} plan entries; plans share {len(rows) - len(runs)})" if len(rows) > len(runs) else ""
    click.echo(f"total: {len(runs)} distinct runs{shared}, {done} done, {len(runs) - done} to run, "
               f"{est['packings_to_generate']} packings to generate, in {out_dir}")
    basis = ", ".join(f"{k} {v['seconds']:.0f} s ({v['from']})" for k, v in sorted(est["cost_basis"].items()))
    click.echo(f"estimated time: {fmt_duration(est['estimated_seconds'])} on {workers} workers"
               + (f" [per run: {basis}]" if basis else ""))


def _summary(outcomes, cached_failed, interrupted=False) -> dict:
    failed = [{"plan": o.plan, "key": o.result.key, "kind": o.result.kind, "status": o.result.status,
               "reason": o.result.reason, "log": str(o.result.log), "cached": o.result.cached}
              for o in outcomes if not o.result.ok] + cached_failed
    counts = Counter(o.result.status for o in outcomes)
    # a run another slt finished while this one waited for its folder's lock was not run here
    found = sum(1 for o in outcomes if o.result.cached)
    return {"ran": len(outcomes) - found, "found_done": found, "status_counts": dict(counts),
            "failed": failed, "interrupted": interrupted}


@click.command("run-plan")
@click.argument("spec")
@profile_option()
@workers_option
@executor_options
@click.option("--dry-run", is_flag=True, help="List the runs, how many are done, and the time left.")
@timeout_option
@click.option("--retries", type=click.IntRange(0), default=0, show_default=True,
              help="Relaunches of a run that timed out or crashed, within this invocation.")
@seed_option(help="Packing seed of the plans.")
@out_option()
@json_option("Machine-readable output on stdout.")
@click.option("--template-root", type=click.Path(file_okay=False), default=None, hidden=True)
@click.pass_context
def run_plan(ctx, spec, profile, workers, executor, dry_run, timeout, retries, seed, out_dir, as_json,
             template_root):
    """Run plans SPEC: `A`, `A..I`, `A,C,F` or `BR`; finished runs are kept and never rerun."""
    kinds = kinds_of(ctx)
    items = expand_spec(spec, profile=profile, seed=seed)
    rows = plan_table(items, out_dir, template_root, kinds, adopt=not dry_run)

    if dry_run:
        est = estimate(rows, out_dir, workers, kinds)
        if as_json:
            click.echo(json.dumps({"spec": spec, "profile": profile, "out": str(out_dir),
                                   "workers": workers, "total": len(distinct(rows)), "entries": len(rows),
                                   "done": sum(r["done"] for r in distinct(rows)), **est,
                                   "runs": [{k: r[k] for k in ("plan", "key", "kind", "params", "done")}
                                            for r in rows]}, indent=1))
        else:
            _print_dry_run(spec, rows, est, workers, out_dir)
        return

    ensure_folder(out_dir, "--out")
    yade = YadeProfile.load()
    if executor.scheduler is None:
        yade.check()  # the runs run here; on a joined cluster YADE is checked on a worker, below
    todo = [(plan, r["planned"]) for (plan, _), r in zip(items, rows) if not r["done"]]
    cached_failed = []
    for (plan, _), r in zip(items, rows):
        if r["done"]:
            st = runner.read_status(r["planned"].result_path(out_dir))
            if st["status"] != "ok":
                cached_failed.append({"plan": plan, "key": r["key"], "kind": r["kind"],
                                      "status": st["status"], "reason": st["reason"],
                                      "log": str(out_dir / "runs" / r["key"] / runner.LOG),
                                      "cached": True})
    try:
        outcomes = _execute_todo(todo, executor, workers, yade, banner=None if as_json else (
            f"{len(rows)} runs in {spec}: {len(rows) - len(todo)} already done, {len(todo)} to run on"),
            desc=f"run-plan {spec}", out_dir=out_dir, timeout=timeout, retries=retries,
            template_root=template_root, kinds=kinds)
    except KeyboardInterrupt:
        finished = sum(runner.is_done(r["planned"], out_dir) for r in rows)
        raise Interrupted(f"{finished} of {len(items)} runs finished and kept; "
                          "rerun the same command to resume") from None

    summary = _summary(outcomes, cached_failed)
    summary["tables"] = _consolidate(sorted({p for p, _ in items}), out_dir, quiet=as_json,
                                     profile=profile, seed=seed)
    summary["total"] = len(items)
    if as_json:
        click.echo(json.dumps(summary, indent=1))
    else:
        mine = [o for o in outcomes if not o.result.cached]
        ok = sum(1 for o in mine if o.result.ok)
        meanwhile = (f", {summary['found_done']} more finished meanwhile by another slt"
                     if summary["found_done"] else "")
        click.echo(f"ran {len(mine)} runs: {ok} ok, {len(mine) - ok} not ok; "
                   f"{len(rows) - len(todo)} were already done{meanwhile}")
        for f in summary["failed"]:
            click.echo(f"  {f['status']:8s} plan {f['plan']} {f['kind']} {f['key']}: {f['reason']} "
                       f"(log {f['log']})")
    if summary["failed"]:
        raise RunError(f"{len(summary['failed'])} of {len(items)} runs did not finish ok (listed above); "
                       "rerun the same command to retry timed-out and crashed runs")


def _execute_todo(todo, executor, workers, yade, banner, desc, out_dir, **kw) -> list:
    """Run what is left on the chosen executor, with a progress bar whose ETA comes from the
    futures as they complete; no executor is started when nothing is left."""
    if not todo:
        if banner:
            click.echo(f"{banner} {workers} workers -> {out_dir}", err=True)
        return []
    from .. import progress
    failures = Counter()
    with executor.make(workers) as ex:
        if banner:
            click.echo(f"{banner} {describe(ex)} -> {out_dir}", err=True)
        if executor.scheduler is not None:
            check_yade(yade, ex)  # waits for the cluster's first worker
        with progress.runs_bar(len(todo), desc, progress.shown(banner is None)) as bar:
            def on_result(outcome):
                if not outcome.result.ok:
                    failures[outcome.result.status] += 1
                    bar.set_postfix_str(", ".join(f"{k} {v}" for k, v in failures.items()))
                bar.update(1)

            return execute(todo, out_dir, ex, profile=yade, on_result=on_result, **kw)


def _consolidate(plans, out_dir: Path, quiet: bool, profile: str, seed: int) -> dict:
    """Each plan's consolidated table (out_dir/plans/<PLAN>/results.csv) via plans.results."""
    consolidate = _consolidator()
    tables = {}
    if consolidate is None:
        return tables
    for plan in plans:
        try:
            frame = consolidate(plan, out_dir, profile=profile, seed=seed)
        except Exception as err:  # noqa: BLE001 - a table problem must not hide the run summary
            tables[plan] = f"error: {err}"
            click.echo(f"slt: warning: plan {plan}: no consolidated table ({err})", err=True)
            continue
        path = out_dir / "plans" / plan / "results.csv"
        tables[plan] = str(path)
        if not quiet:
            rows = f" ({len(frame)} rows)" if hasattr(frame, "__len__") else ""
            click.echo(f"plan {plan}: table {path}{rows}")
    return tables
