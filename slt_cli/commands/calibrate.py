"""``slt calibrate FILE.yaml``: micro-parameters from lab properties (section 4 of the paper).

Default mode: the analytic sets (lookup tables, eqs. 11-19) are simulated (Brazilian + UCS), adjusted by
rule until sigma_t, fc and E are within the tolerance, and the final set is checked against the triaxial
peaks; report.md, report.json and a figure go to ``--report`` (default ``OUT/calibrate/<name>/``).
``--analytic``: tables and equations only, no simulation.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import click

from .. import export
from ..files import write_atomic
from ..options import (ensure_folder, json_option, kinds_of, out_option, profile_option, seed_option,
                       timeout_option, workers_option)

def _tolerance(ctx, param, value):
    if value is None:
        return None
    from pydantic_core import PydanticCustomError

    from ..inputs import parse_tolerance
    try:
        return parse_tolerance(value)
    except PydanticCustomError as err:
        raise click.BadParameter(str(err)) from None


def _tables(inp, file, override):
    """The coefficient tables; a bad set names where it was chosen (--tables or options.tables)."""
    from .. import inputs, lookup
    from ..errors import TableError

    try:
        return lookup.load(inputs.tables_location(inp, file, override))
    except TableError as err:
        where = "--tables" if override else f"{file}: options.tables"
        raise TableError(f"{where}: {err}") from None


def folder_name(name: str) -> str:
    return re.sub(r"[^\w.-]+", "_", name).strip("_") or "calibration"


@click.command("calibrate")
@click.argument("file", metavar="FILE.yaml")
@click.option("--analytic", is_flag=True, help="Tables and equations only, no simulation.")
@json_option("Print the result (the report object) as JSON, SI units.")
@click.option("--tables", "tables_opt", metavar="paper|yade|DIR", default=None,
              help="Coefficient tables: the paper's, the YADE fits, or a folder (overrides options.tables).")
@profile_option(None, "Specimen profile of the simulations [default: options.profile, else fast].")
@seed_option(None, "Packing seed [default: options.seed, else 1].")
@workers_option
@out_option("Output folder of the runs (shared with run-plan: finished runs are reused).")
@click.option("--report", "report_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for report.md, report.json and ucs_curves.png [default: OUT/calibrate/<name>].")
@timeout_option
@click.option("--max-iter", type=click.IntRange(0), default=None,
              help="Adjusted sets simulated at most [default: options.max_iter, else 3].")
@click.option("--tolerance", callback=_tolerance, default=None, metavar="FRACTION|N%",
              help="Allowed |sim/lab - 1| of sigma_t, fc and E, e.g. 0.1 or 10% [default: options.tolerance].")
@click.option("--strength-target", type=click.Choice(("sigma_t", "fc", "both")), default=None,
              help="What sets sigma_cn when adjusting: sigma_t (the paper, eq. 11), fc, or both "
                   "[default: options.strength_target, else sigma_t].")
@click.option("--template-root", type=click.Path(file_okay=False), default=None, hidden=True)
@click.pass_context
def calibrate(ctx, file, analytic, as_json, tables_opt, profile, seed, workers, out_dir, report_dir, timeout,
              max_iter, tolerance, strength_target, template_root):
    """Calibrate contact-bond micro-parameters for the rock described in FILE.yaml."""
    from .. import inputs
    from ..calibrate import calibrate as run_calibration
    from ..calibrate import paper_case

    inp = inputs.load(file)
    tables = _tables(inp, file, tables_opt)
    if analytic:
        _analytic(inp, tables, file, as_json)
        return

    from ..calibrate import verify as V
    from ..calibrate.report import render as render_analytic
    from ..errors import Interrupted, RunError

    o = inp.options
    settings = V.Settings(profile=profile or o.profile, seed=o.seed if seed is None else seed,
                          tolerance=o.tolerance if tolerance is None else tolerance,
                          max_iter=o.max_iter if max_iter is None else max_iter, adjust_kk=o.adjust_kk,
                          target=strength_target or o.strength_target,
                          workers=workers, out=out_dir, timeout=timeout, template_root=template_root,
                          kinds=kinds_of(ctx))
    ensure_folder(out_dir, "--out")
    report_dir = ensure_folder(report_dir, "--report") if report_dir else out_dir / "calibrate" / folder_name(inp.name)
    say = (lambda msg: None) if as_json else (lambda msg: click.echo(f"slt: {msg}", err=True))
    held = {}

    def verify_step(i, start):
        held["start"] = start
        return V.verify(i, start, settings, progress=say)

    try:
        doc = run_calibration(inp, tables, verify=verify_step)
    except KeyboardInterrupt:
        raise Interrupted(f"finished runs are kept in {out_dir}; rerun the same command to resume") from None

    start = held["start"]
    doc["input"] = {"file": str(file), **inp.model_dump()}
    comparison = None
    if paper_case.is_paper_sandstone(inp):
        comparison = paper_case.compare(inp, start)
        doc["paper"] = paper_case.verified_comparison(doc)
        doc["paper"]["analytic"] = comparison
    doc["report"] = write_report(doc, report_dir, render_analytic(start, comparison))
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


def write_report(doc: dict, report_dir: Path, analytic_text: str) -> dict:
    from ..calibrate import figure, markdown
    report_dir.mkdir(parents=True, exist_ok=True)
    png = figure.ucs_curves(doc, report_dir / "ucs_curves.png")
    doc["figure"] = png.name if png else None
    paths = {"dir": str(report_dir), "md": str(report_dir / "report.md"), "json": str(report_dir / "report.json"),
             "figure": str(png) if png else None}
    doc["report"] = paths
    doc["export"] = export.report_files(doc, report_dir)  # micro.json, final_set_yade.py, PFC2D listing
    write_atomic(report_dir / "report.json", json.dumps(doc, indent=2, default=str) + "\n")
    write_atomic(report_dir / "report.md", markdown.render(doc, analytic_text) + "\n")
    return paths


def _pct(e) -> str:
    return "" if e is None else f" ({e * 100:+.1f}%)"


def summary(doc: dict) -> str:
    from ..units import fmt_gpa, fmt_mm, fmt_mpa
    s, c = doc["settings"], doc["counts"]
    adjusted = sum(1 for t in doc["trials"] if t["stage"] != "candidates")
    state = "converged" if doc["converged"] else "not converged"
    out = [f"{doc['name']}: calibrated by simulation (profile {s['profile']}, seed {s['seed']}, "
           f"tolerance {s['tolerance'] * 100:g}%): {state} after {adjusted} adjusted set(s); {doc['stop_reason']}"]
    if doc.get("diagnosis"):
        out.append(f"  why: {doc['diagnosis']}")
    fin = doc.get("final")
    if fin:
        m, sim, err, lab = fin["micro"], fin["simulated"], fin["errors"], doc["lab"]
        out.append(f"  final set {fin['set']}: Rmin {fmt_mm(m['rmin'])}, Rmax/Rmin {m['ratio']:g}, "
                   f"sigma_cn {fmt_mpa(m['sigma_cn'])}, tau_cs {fmt_mpa(m['tau_cs'])}, kk {m['kk']:.4g}, "
                   f"E_c {fmt_gpa(m['E_c'])}, mu {m['mu']:g}")
        parts = []
        for q, fmt in (("sigma_t", fmt_mpa), ("fc", fmt_mpa), ("E", fmt_gpa)):
            if q in sim:
                parts.append(f"{q} {fmt(sim[q])} vs {fmt(lab[q])}{_pct(err.get(q))}")
        if "nu" in sim:
            parts.append(f"nu {sim['nu']:.3f} vs {lab['nu']:.3f}{_pct(err.get('nu'))}")
        out.append("  simulated vs lab: " + ", ".join(parts))
        for tx in fin["triaxial"]:
            got = "failed" if tx["sigma1_peak"] is None else fmt_mpa(tx["sigma1_peak"])
            out.append(f"  triaxial sigma3 {fmt_mpa(tx['confining'])}: sigma1 peak {got} vs "
                       f"{fmt_mpa(tx['peak_lab'])}{_pct(tx['error'])}")
    out.append(f"  runs: {c['runs']} ({c['launched']} launched, {c['cached']} reused, {c['failed']} not ok)")
    for f in doc["failures"]:
        out.append(f"  {f['status']:8s} {f['set']} {f['test']} {f['key']}: {f['reason']} (log {f['log']})")
    r = doc["report"]
    out.append(f"  report: {r['md']} (+ report.json" + (", ucs_curves.png" if r["figure"] else "") + ")")
    return "\n".join(out)


def _analytic(inp, tables, file, as_json) -> None:
    from ..calibrate import calibrate as run_calibration
    from ..calibrate import paper_case
    from ..calibrate.report import render

    result = run_calibration(inp, tables, verify=None)
    comparison = paper_case.compare(inp, result) if paper_case.is_paper_sandstone(inp) else None
    if as_json:
        doc = result.as_dict()
        doc["input"] = {"file": str(file), **inp.model_dump()}
        if comparison:
            doc["paper_comparison"] = comparison
        click.echo(json.dumps(doc, indent=2, sort_keys=False))
    else:
        click.echo(render(result, comparison))

