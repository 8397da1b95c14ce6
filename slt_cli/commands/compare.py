"""``slt compare LEFT RIGHT``: two coefficient table sets side by side, with table 6's theoretical ranges."""

from __future__ import annotations

import json

import click

from ..options import json_option


@click.command("compare")
@click.argument("left", default="paper", metavar="LEFT")
@click.argument("right", default="yade", metavar="RIGHT")
@click.option("--coefficient", "coefficients", multiple=True, metavar="NAME",
              help="Only these coefficients (repeatable), e.g. --coefficient K_D.")
@click.option("--summary", "summary_only", is_flag=True, help="Only the per-coefficient summary.")
@json_option("Print summary and cells as JSON.")
def compare(left, right, coefficients, summary_only, as_json):
    """Compare table sets LEFT and RIGHT ('paper', 'yade' or folders; default paper vs yade)."""
    from ..errors import InputError
    from .. import compare as cmp

    doc = cmp.compare(left, right)
    if coefficients:
        known = {s["coefficient"] for s in doc["summary"]}
        unknown = [c for c in coefficients if c not in known]
        if unknown:
            raise InputError(f"--coefficient {unknown[0]!r} is in neither table set; they hold "
                             f"{', '.join(sorted(known))}")
        doc["summary"] = [s for s in doc["summary"] if s["coefficient"] in coefficients]
        doc["cells"] = [c for c in doc["cells"] if c["coefficient"] in coefficients]
    if as_json:
        click.echo(json.dumps(doc if not summary_only else {k: doc[k] for k in ("left", "right", "summary")},
                              indent=1))
    else:
        click.echo(cmp.render(doc, cells=not summary_only))
