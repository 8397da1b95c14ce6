"""``slt run TEST``: one simulated lab test on YADE, its macro properties printed.

    slt run ucs --profile smoke --json
    slt run shear --normal-stress 5MPa --sigma-cn 20MPa --tau-cs 50MPa
    slt run biaxial --confining 6MPa --profile fast

Micro-parameters accept units (``0.2mm``, ``20MPa``, ``10GPa``); a plain number is in the unit the
option's help names.  Results go to ``--out DIR`` (default ``./slt-out``): a finished run is
reused, never recomputed.  A failed run prints one line with its reason and exits 4.
"""

from __future__ import annotations

import json
import math

import click

from ..options import json_option, out_option, profile_option, seed_option, timeout_option

from ..engine import scenes
from ..engine.kinds import KINDS
from ..errors import RunError
from ..units import parse_quantity

# option -> (spec micro key, dimension, default unit of a plain number, help)
MICRO_OPTIONS = {
    "rmin": ("rmin", "length", "mm", "minimum disk radius Rmin (plain number: mm)"),
    "ratio": ("ratio", "dimensionless", None, "Rmax/Rmin"),
    "sigma_cn": ("sigma_cn", "pressure", "MPa", "contact bond normal strength (plain number: MPa)"),
    "tau_cs": ("tau_cs", "pressure", "MPa", "contact bond shear strength (plain number: MPa)"),
    "kk": ("kk", "dimensionless", None, "stiffness ratio kn/ks"),
    "ec": ("E_c", "pressure", "GPa", "contact modulus E_c (plain number: GPa)"),
    "mu": ("mu", "dimensionless", None, "particle friction coefficient"),
    "porosity": ("porosity", "dimensionless", None, "2D porosity of the packing"),
    "density": ("density", "dimensionless", None, "disk density, kg/m3"),
    "damping": ("damping", "dimensionless", None, "local damping (0.7 as in PFC)"),
}
LOADING_OPTIONS = {
    "confining": ("confining", "pressure", "MPa", "biaxial confining stress (plain number: MPa)"),
    "normal_stress": ("normal_stress", "pressure", "MPa", "direct shear normal stress (plain number: MPa)"),
}


def _parse(value, dimension, default_unit, field):
    return parse_quantity(value, dimension, field, default_unit)


def _options(fn):
    for name, (_, _, _, help_) in reversed(list({**MICRO_OPTIONS, **LOADING_OPTIONS}.items())):
        fn = click.option("--" + name.replace("_", "-"), name, default=None, metavar="Q", help=help_)(fn)
    return fn


def build_spec(test, profile, seed, values: dict, elastic_only=False, numerics=None) -> dict:
    """The run's spec from CLI values (strings with units or None)."""
    micro, loading = {}, {}
    for table, target in ((MICRO_OPTIONS, micro), (LOADING_OPTIONS, loading)):
        for name, (key, dim, unit, _) in table.items():
            if values.get(name) is not None:
                target[key] = _parse(values[name], dim, unit, "--" + name.replace("_", "-"))
    if elastic_only:
        loading["elastic_only"] = 1.0
    return scenes.test_spec(test, micro=micro, loading=loading, profile=profile, seed=seed,
                            numerics=numerics)


def execute(spec, out, timeout):
    """Run one spec; the seam tests and callers swap (runner.run_one)."""
    from ..engine import runner

    return runner.run_one(spec, out, timeout=timeout)


def _estimate(spec: dict, out_dir) -> tuple[float, str]:
    """Seconds the run should take (median of finished runs of its kind and profile, else guessed)."""
    from ..engine import costs
    return costs.CostModel.from_out_dir(out_dir).cost(spec["kind"], spec["profile"])


def human(props: dict, kinds=KINDS) -> str:
    kind = props["kind"]
    parts = kinds[kind].summary(props)
    head = (f"{kind}: " + ", ".join(parts) + f"  ({props['n_disks']} disks, coordination "
            f"{props['coordination']:.2f}, {props['steps']} steps, {props['wall_time']:.1f} s)")
    return head + f"\nresult: {props['path']}"


@click.command("run")
@click.argument("test", type=click.Choice(KINDS.names))
@_options
@click.option("--elastic-only", is_flag=True, help="ucs: stop once E and nu are measured (first damage); fc is then a lower bound")
@profile_option()
@seed_option()
@out_option()
@timeout_option
@json_option("Print the macro properties (SI) and the HDF5 path as JSON.")
def run(test, elastic_only, profile, seed, out_dir, timeout, as_json, **values):
    """Run one simulated lab test TEST and print its macro properties."""
    from ..engine.parse import macro_properties

    from .. import progress

    spec = build_spec(test, profile, seed, values, elastic_only=elastic_only)
    show = progress.shown(as_json)
    seconds, how = _estimate(spec, out_dir) if show else (0.0, "")
    with progress.one_run(f"{test} ({profile})", seconds, how, show):
        result = execute(spec, str(out_dir), timeout)
    if result.status != "ok":
        raise RunError(f"run {result.key} ({test}, profile {profile}) {result.status}: {result.reason}"
                       f" (log: {result.log})")
    props = macro_properties(result.path)
    if props["status"] != "ok":
        raise RunError(f"run {result.key} ({test}) failed: {props['reason']}")
    props["key"] = result.key
    props["cached"] = bool(result.cached)
    if as_json:
        clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in props.items()}
        click.echo(json.dumps(clean, sort_keys=True, default=str))
    else:
        click.echo(human(props))
