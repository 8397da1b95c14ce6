"""``slt calibrate FILE.yaml``: micro-parameters from lab properties (section 4 of the paper).

Default mode: the analytic sets (lookup tables, eqs. 11-19) are simulated, then the solver moves every
lever until every lab property (target) is within the tolerance on the mean over the seeds, or what cannot
be met is given up in priority order; report.md, report.json and figures go to ``--report`` (default
``OUT/calibrate/<name>/<profile>/``).
``--analytic``: tables and equations only, no simulation.  ``--dry-run``: the runs it would start and
their cost, nothing run (``calibrate_dry_run.py``).  At a terminal a progress bar counts the runs.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import click

from .. import export
from ..files import write_atomic
from ..options import (ensure_folder, executor_options, json_option, kinds_of, out_option, profile_option,
                       seed_option, timeout_option, workers_option)

def _tolerance(ctx, param, value):
    if value is None:
        return None
    from pydantic_core import PydanticCustomError

    from ..inputs import parse_tolerance
    try:
        return parse_tolerance(value)
    except PydanticCustomError as err:
        raise click.BadParameter(str(err)) from None


def _tables(inp, file, override, profile):
    """The coefficient tables (``auto``: YADE's if fitted at ``profile``); a bad set names where it was
    chosen (--tables or options.tables)."""
    from .. import inputs, lookup
    from ..errors import TableError

    try:
        return lookup.load(inputs.tables_location(inp, file, override), profile=profile)
    except TableError as err:
        where = "--tables" if override else f"{file}: options.tables"
        raise TableError(f"{where}: {err}") from None


def _bond_range(ctx, param, value):
    if value is None:
        return None
    from pydantic import ValidationError

    from ..inputs import Options
    try:
        return Options(bond_range=value if value == "auto" else float(value)).bond_range
    except (ValueError, ValidationError) as err:
        msg = err.errors()[0]["msg"] if isinstance(err, ValidationError) else "must be 0, auto or a number"
        raise click.BadParameter(msg) from None


FOLDER_NAME_MAX = 80  # characters of the name in the report folder's name (a file name is at most 255 bytes)


def folder_name(name: str) -> str:
    """The report folder's name for a rock's name; a long name is cut and keeps a hash of the whole."""
    import hashlib
    text = re.sub(r"[^\w.-]+", "_", name).strip("_") or "calibration"
    if len(text.encode()) <= FOLDER_NAME_MAX:
        return text
    cut = text.encode()[:FOLDER_NAME_MAX - 9].decode(errors="ignore")
    return f"{cut}-{hashlib.sha256(name.encode()).hexdigest()[:8]}"


def _check_specimens(inp, file, profile: str) -> None:
    """A specimen too large to be meant (scenes.MAX_DISKS) is refused before any run, naming the field."""
    from ..engine import scenes
    from ..engine.kinds import KINDS
    from ..errors import InputError

    for kind in KINDS.names:
        try:
            scenes.test_spec(kind, micro={"rmin": inp.particles.rmin, "ratio": inp.particles.ratio},
                             profile=profile)
        except InputError as err:
            if str(err).startswith("micro.rmin "):
                raise InputError(f"{file}: particles.rmin: {str(err)[len('micro.rmin '):]}") from None
            raise


@click.command("calibrate")
@click.argument("file", metavar="FILE.yaml")
@click.option("--analytic", is_flag=True, help="Tables and equations only, no simulation.")
@click.option("--dry-run", is_flag=True,
              help="Say which runs the calibration would start (done or to run), and what they cost; run nothing.")
@json_option("Print the result (the report object) as JSON, SI units.")
@click.option("--tables", "tables_opt", metavar="auto|paper|yade|DIR", default=None,
              help="Coefficient tables: the paper's, the YADE fits, a folder, or auto (YADE's when fitted at "
                   "the run's profile, else the paper's) [default: options.tables, else auto].")
@profile_option(None, "Specimen profile of the simulations [default: options.profile, else fast].")
@seed_option(None, "Packing seed [default: options.seed, else 1].")
@workers_option
@executor_options
@out_option("Output folder of the runs (shared with run-plan: finished runs are reused).")
@click.option("--report", "report_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for report.md, report.json and the figures [default: OUT/calibrate/<name>/<profile>].")
@timeout_option
@click.option("--max-iter", type=click.IntRange(0), default=None,
              help="Solver iterations at most [default: options.max_iter, else 8].")
@click.option("--max-runs", type=click.IntRange(1), default=None,
              help="Run budget: candidates, iterations, biaxials, seed replicates; at least the runs every calibration "
                   "makes (refused below) [default: options.max_runs, else 30].")
@click.option("--seeds", "n_seeds", type=click.IntRange(1), default=None,
              help="Packing seeds the final set is run on [default: options.seeds, else 2].")
@click.option("--tolerance", callback=_tolerance, default=None, metavar="FRACTION|N%",
              help="Allowed |sim/lab - 1| of every target, e.g. 0.1 or 10% [default: options.tolerance].")
@click.option("--bond-range", callback=_bond_range, default=None, metavar="0|auto|GAMMA",
              help="Bond range gamma: 0, auto (used only when fc/sigma_t is out of reach without it) or a value "
                   "<= 2 [default: options.bond_range, else auto].")
@click.option("--approach", type=click.Choice(["auto", "none", "smoke", "fast", "paper"]), default=None,
              help="Iterate at this cheaper profile with its measured bias to --profile, then finish at --profile "
                   "(auto: smoke for fast, fast for paper, none for smoke) [default: options.approach, else none].")
@click.option("--template-root", type=click.Path(file_okay=False), default=None, hidden=True)
@click.pass_context
def calibrate(ctx, file, analytic, dry_run, as_json, tables_opt, profile, seed, workers, executor, out_dir, report_dir,
              timeout, max_iter, max_runs, n_seeds, tolerance, bond_range, approach, template_root):
    """Calibrate contact-bond micro-parameters for the rock described in FILE.yaml."""
    from .. import inputs
    from ..calibrate import paper_case
    from ..calibrate.analytic import calibrate_analytic

    if analytic and dry_run:  # the analytic mode runs nothing: there is no plan of runs to show
        raise click.UsageError("--dry-run shows the runs of a calibration by simulation; --analytic runs none: "
                               "give one of them")
    inp = inputs.load(file)
    if not analytic:
        _check_specimens(inp, file, profile or inp.options.profile)
    tables = _tables(inp, file, tables_opt, profile or inp.options.profile)
    if analytic:  # the start it prints is the simulation's at the profile and bond range given here
        o = inp.options.model_copy(update={k: v for k, v in (("profile", profile), ("bond_range", bond_range))
                                           if v is not None})
        _analytic(inp.model_copy(update={"options": o}), tables, file, as_json)
        return

    from ..calibrate import verify as V
    from ..calibrate.report import render as render_analytic
    from ..errors import Interrupted, RunError

    o = inp.options
    settings = V.Settings(profile=profile or o.profile, seed=o.seed if seed is None else seed,
                          seeds=o.seeds if n_seeds is None else n_seeds,
                          tolerance=o.tolerance if tolerance is None else tolerance,
                          max_iter=o.max_iter if max_iter is None else max_iter,
                          max_runs=o.max_runs if max_runs is None else max_runs, kk_free=o.adjust_kk,
                          bond_range=o.bond_range if bond_range is None else bond_range,
                          approach=o.approach if approach is None else approach, approach_runs=o.approach_runs,
                          workers=workers, out=out_dir, timeout=timeout, template_root=template_root,
                          kinds=kinds_of(ctx), executor=executor)
    if dry_run:
        _dry_run(inp, tables, settings, as_json)
        return
    ensure_folder(out_dir, "--out")
    # keyed by profile: a rerun at another profile does not overwrite this one
    # made and tried before the first run, so that the report has a place when the runs are done
    report_dir = (ensure_folder(report_dir, "--report") if report_dir
                  else ensure_folder(out_dir / "calibrate" / folder_name(inp.name) / settings.profile,
                                     "the report folder (--report)"))
    from .. import progress
    shown = progress.shown(as_json)

    def say(msg):
        if not as_json:
            progress.echo(f"slt: {msg}", shown)

    start = calibrate_analytic(inp, tables)  # section 4's answer: the simulated loop starts from it
    for w in start.warnings:  # coefficients read beyond the tables: the loop corrects the start
        progress.echo(f"slt: warning: {w}", shown)
    # the bar counts distinct runs against the budget (its ETA is the budget's: the loop may stop sooner)
    with progress.runs_bar(settings.max_runs, f"calibrate {inp.name}, runs of the budget", shown) as bar:
        try:
            doc = V.verify(inp, start, settings, progress=say, tables=tables, on_run=progress.distinct_runs(bar))
        except KeyboardInterrupt:
            raise Interrupted(f"finished runs are kept in {out_dir}; rerun the same command to resume") from None

    doc["input"] = {"file": str(file), **inp.model_dump()}
    comparison = None
    if paper_case.is_paper_sandstone(inp):
        comparison = paper_case.compare(inp, start)
        doc["paper"] = paper_case.verified_comparison(doc)
        doc["paper"]["analytic"] = comparison
    doc["report"] = write_report(doc, report_dir, render_analytic(start, comparison),
                                 warn=lambda msg: progress.echo(f"slt: warning: {msg}", shown))
    if as_json:
        click.echo(json.dumps(doc, indent=2, default=str))
    else:
        click.echo(summary(doc))
    if doc["failures"]:
        f = doc["failures"][0]
        more = f" and {len(doc['failures']) - 1} more" if len(doc["failures"]) > 1 else ""
        raise RunError(f"{len(doc['failures'])} of {doc['counts']['runs']} runs did not finish ok "
                       f"({f['set']} {f['test']}: {f['status']}: {f['reason']}{more}); finished runs are kept, "
                       f"see {doc['report']['md']}; rerun the same command to retry timed-out and crashed runs")


def write_report(doc: dict, report_dir: Path, analytic_text: str, warn=None) -> dict:
    """report.json first (the result), then the figures and the export files, then report.md and report.json
    again with what they made.  A figure or an export that cannot be written is a warning (``warn``), never
    a lost report."""
    from ..calibrate import figure, markdown
    from ..calibrate.sanity import notes
    from ..calibrate.verdict import verdict
    from ..errors import SltError

    warn = warn or (lambda msg: click.echo(f"slt: warning: {msg}", err=True))
    report_dir.mkdir(parents=True, exist_ok=True)
    paths = {"dir": str(report_dir), "md": str(report_dir / "report.md"), "json": str(report_dir / "report.json"),
             "figure": None}
    doc["report"] = paths
    doc["verdict"], doc["sanity"] = verdict(doc), notes(doc)
    doc["figure"] = doc["tradeoff_figure"] = None
    write_atomic(report_dir / "report.json", json.dumps(doc, indent=2, default=str) + "\n")
    doc["figures"] = {}
    for key, draw, name in (("envelope", figure.envelope, "envelope.png"),
                            ("final_curves", figure.final_curves, "final_curves.png"),
                            ("figure", figure.ucs_curves, "ucs_curves.png"),
                            ("tradeoff_figure", figure.tradeoff, "tradeoff.png")):
        try:
            png = draw(doc, report_dir / name)
        except (SltError, OSError) as err:
            warn(f"figure {report_dir / name} not written ({err}); the report is complete without it")
            png = None
        doc["figures"][key] = png.name if png else None
        if key in ("figure", "tradeoff_figure"):
            doc[key] = png.name if png else None
    from ..specimen_figure import draw as draw_cracks
    doc["crack_figures"] = {}
    for label, result, png, title in figure.crack_jobs(doc, report_dir):
        try:
            doc["crack_figures"][label] = draw_cracks(result, png, title=title).name
        except (SltError, OSError) as err:
            warn(f"figure {png} not written ({err}); the report is complete without it")
    doc["figures"].update({f"crack {k}": v for k, v in doc["crack_figures"].items()})
    paths["figure"] = str(report_dir / doc["figure"]) if doc["figure"] else None
    try:
        doc["export"] = export.report_files(doc, report_dir)  # micro.json, final_set_yade.py, PFC2D listing
    except (SltError, OSError) as err:
        warn(f"the export files were not written to {report_dir} ({err}); `slt export` makes them later")
        doc["export"] = {"files": {}, "skipped": {"all": str(err)}}
    write_atomic(report_dir / "report.json", json.dumps(doc, indent=2, default=str) + "\n")
    write_atomic(report_dir / "report.md", markdown.render(doc, analytic_text) + "\n")
    return paths


def summary(doc: dict) -> str:
    """The terminal's summary: the verdict, the final set, one line per target, why each miss in plain words
    (whole, wrapped), the next step, the sanity notes, runs, where the report is."""
    import textwrap

    from ..calibrate.markdown import final_set_text, target_rows
    from ..calibrate.sanity import notes
    from ..calibrate.summary import runs_text
    from ..calibrate.verdict import label, verdict
    s, c = doc["settings"], doc["counts"]
    v = verdict(doc, full=True)

    def wrap(text, first="  "):
        return textwrap.wrap(text, width=110, initial_indent=first, subsequent_indent="      ",
                             break_on_hyphens=False, break_long_words=False)

    out = wrap(f"{doc['name']} (profile {s['profile']}, {c['iterations']} solver iteration(s)): {v['headline']}", "")
    for w in doc.get("warnings", []):
        out += wrap(f"warning: {w}")
    if doc.get("final"):
        out.append(f"  final set {doc['final']['set']}: {final_set_text(doc['final']['micro'])}")
        rows = target_rows(doc)
        width = [max(len(r[i]) for r in rows) for i in range(4)]
        for r in rows:
            out.append("  " + "  ".join(x.ljust(w) for x, w in zip(r[:4], width)) + f"  {r[4]}")
        for name, why in v["missed"].items():
            out += wrap(f"{label(name)}: {why}")
    out += wrap(f"next: {v['next_step']}")
    for n in (doc.get("sanity") if "sanity" in doc else notes(doc)):
        out += wrap(f"check: {n}")
    out.append(f"  runs: {runs_text(doc)} ({c['launched']} launched, {c['cached']} reused, "
               f"{c['failed']} not ok)")
    for f in doc["failures"]:
        out.append(f"  {f['status']:8s} {f['set']} {f['test']} {f['key']}: {f['reason']} (log {f['log']})")
    r = doc["report"]
    pngs = [n for n in (doc.get("figures") or {}).values() if n]
    out.append(f"  report: {r['md']} (+ report.json" + "".join(f", {n}" for n in pngs) + ")")
    return "\n".join(out)


def _dry_run(inp, tables, settings, as_json) -> None:
    from ..calibrate.analytic import calibrate_analytic
    from . import calibrate_dry_run

    start = calibrate_analytic(inp, tables)
    for w in start.warnings:
        click.echo(f"slt: warning: {w}", err=True)
    d = calibrate_dry_run.plan(inp, start, settings)
    click.echo(json.dumps(d, indent=1) if as_json else calibrate_dry_run.render(d))


def _analytic(inp, tables, file, as_json) -> None:
    from ..calibrate import paper_case
    from ..calibrate.analytic import calibrate_analytic
    from ..calibrate.report import render

    result = calibrate_analytic(inp, tables)
    comparison = paper_case.compare(inp, result) if paper_case.is_paper_sandstone(inp) else None
    if as_json:
        doc = result.as_dict()
        doc["input"] = {"file": str(file), **inp.model_dump()}
        if comparison:
            doc["paper_comparison"] = comparison
        click.echo(json.dumps(doc, indent=2, sort_keys=False))
    else:
        click.echo(render(result, comparison))

