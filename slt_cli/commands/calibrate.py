"""``slt calibrate FILE.yaml``: micro-parameters from lab properties (section 4 of the paper).

Today the calibration is analytic (lookup tables and eqs. 11-19).  The simulation check will plug in
through ``slt_cli.calibrate.calibrate(..., verify=...)``; until then running without ``--analytic``
says so and gives the analytic result.
"""

from __future__ import annotations

import json

import click


@click.command("calibrate")
@click.argument("file", metavar="FILE.yaml")
@click.option("--analytic", is_flag=True,
              help="Tables and equations only, no simulation (the only mode available so far).")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON (SI units).")
@click.option("--tables", "tables_opt", metavar="paper|yade|DIR", default=None,
              help="Coefficient tables: the paper's, the YADE fits, or a folder (overrides options.tables).")
def calibrate(file, analytic, as_json, tables_opt):
    """Calibrate contact-bond micro-parameters for the rock described in FILE.yaml."""
    from .. import inputs, lookup
    from ..calibrate import calibrate as run_calibration
    from ..calibrate import paper_case
    from ..calibrate.report import render

    inp = inputs.load(file)
    tables = lookup.load(inputs.tables_location(inp, file, tables_opt))
    if not analytic:
        click.echo("slt: note: simulation verification is not available yet; "
                   "showing the analytic calibration (use --analytic to silence this)", err=True)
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
