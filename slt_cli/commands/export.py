"""``slt export REPORT.json --to yade|pfc2d|json [--out DIR]``: the calibrated set, taken away.

    slt export slt-out/calibrate/sandstone/smoke/report.json --to yade
    slt export report.json --to json --to pfc2d --out mine/

Writes ``final_set_yade.py`` (a self-contained YADE script of the final set's UCS test, the packing
embedded), ``micro.json`` (the set in SI with units and the YADE version) or ``final_set_pfc2d.txt``
(PFC2D linear contact bond commands, untested: PFC is commercial) to ``--out`` (default: the
report's folder).  The mapping between the three is docs/export.md.
"""

from __future__ import annotations

from pathlib import Path

import click


@click.command("export")
@click.argument("report", metavar="REPORT.json", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--to", "targets", type=click.Choice(("yade", "pfc2d", "json")), multiple=True,
              help="What to write (repeatable) [default: all three].")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder to write into [default: the report's folder].")
def export(report, targets, out_dir):
    """Export the final set of a calibration report to YADE, PFC2D or JSON."""
    from .. import export as ex
    from ..options import ensure_folder

    if out_dir is not None:
        ensure_folder(out_dir, "--out")
    doc = ex.load_report(report)
    made = ex.write(doc, out_dir or report.parent, targets or ex.TARGETS, base=report.parent.resolve())
    for t, path in made.items():
        click.echo(f"wrote {path}" + ("  (PFC2D commands, not tested: PFC is commercial)" if t == "pfc2d" else ""))
