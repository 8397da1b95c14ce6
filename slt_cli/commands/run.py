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
from typing import NamedTuple

import click

from ..options import ensure_folder, json_option, out_option, profile_option, seed_option, timeout_option

from .. import equations as eq
from ..engine import scenes
from ..engine.kinds import KINDS
from ..errors import InputError, RunError
from ..units import FRICTION_MAX, PLAUSIBLE_MAX, RATIO_MAX, fmt_duration, parse_quantity

class Opt(NamedTuple):
    """One micro or loading option: its spec key, how a plain number reads, and its range in the
    option's own unit (so an error says ``--ec: must be > 0, got -1 GPa``)."""

    key: str
    dimension: str
    unit: str | None          # unit of a plain number and of the messages; None: dimensionless
    help: str
    low: float | None = None  # None: no lower bound
    low_open: bool = False    # True: the value must exceed low
    high: float | None = None


_STRESS_MAX, _MODULUS_MAX, _RADIUS_MAX = (PLAUSIBLE_MAX[d] for d in ("stress", "modulus", "radius"))
MICRO_OPTIONS = {
    "rmin": Opt("rmin", "length", "mm", "minimum disk radius Rmin (plain number: mm)",
                0, True, _RADIUS_MAX * 1e3),
    "ratio": Opt("ratio", "dimensionless", None, "Rmax/Rmin", 1, False, RATIO_MAX),
    "sigma_cn": Opt("sigma_cn", "pressure", "MPa", "contact bond normal strength (plain number: MPa)",
                    0, True, _STRESS_MAX / 1e6),
    "tau_cs": Opt("tau_cs", "pressure", "MPa", "contact bond shear strength (plain number: MPa)",
                  0, True, _STRESS_MAX / 1e6),
    "kk": Opt("kk", "dimensionless", None, "stiffness ratio kn/ks", 0, True),
    "ec": Opt("E_c", "pressure", "GPa", "contact modulus E_c (plain number: GPa)",
              0, True, _MODULUS_MAX / 1e9),
    "mu": Opt("mu", "dimensionless", None, "particle friction coefficient", 0, False, FRICTION_MAX),
    "porosity": Opt("porosity", "dimensionless", None, "2D porosity of the packing"),
    "density": Opt("density", "dimensionless", None, "disk density, kg/m3", 0, True),
    "damping": Opt("damping", "dimensionless", None, "local damping (0.7 as in PFC)"),
    "bond_range": Opt("bond_range", "dimensionless", None, "bond range gamma: bond every pair with gap <= "
                      "gamma (R1 + R2) (default 0: the touching pairs)", 0, False, eq.BOND_RANGE_MAX),
    "cluster_size": Opt("cluster_size", "dimensionless", None, "grain clusters: mean disks per cluster (default "
                        "0: none; else 2-100)", 0, False, scenes.CLUSTER_SIZE_RANGE[1]),
    "cluster_strength": Opt("cluster_strength", "dimensionless", None, "bonds inside a cluster carry this "
                            "times sigma_cn and tau_cs (default 1)", *scenes.CLUSTER_STRENGTH_RANGE[:1], False,
                            scenes.CLUSTER_STRENGTH_RANGE[1]),
    "rolling_stiffness": Opt("rolling_stiffness", "dimensionless", None, "moment-carrying bonds: rolling "
                             "stiffness kr = this * ks * R1 * R2 at every disk contact (YADE's alphaKr; default "
                             "0: no contact moments)", 0, False, scenes.ROLLING_STIFFNESS_MAX),
    "rolling_friction": Opt("rolling_friction", "dimensionless", None, "with --rolling-stiffness: a contact "
                            "without a bond carries a rolling moment of at most this * min(R1, R2) * Fn "
                            "(YADE's etaRoll; default 0: it rolls freely)", 0, False, scenes.ROLLING_FRICTION_MAX),
}
LOADING_OPTIONS = {
    "confining": Opt("confining", "pressure", "MPa", "biaxial confining stress (plain number: MPa)",
                     0, False, _STRESS_MAX / 1e6),
    "normal_stress": Opt("normal_stress", "pressure", "MPa",
                         "direct shear normal stress (plain number: MPa)",
                         0, False, _STRESS_MAX / 1e6),
}
LONG_RUN = 3600.0  # s: a run estimated longer than this is announced before it starts
_SCALE = {"mm": 1e-3, "MPa": 1e6, "GPa": 1e9, None: 1.0}


def _parse(value, opt: Opt, name: str) -> float:
    """The option's value in SI, refused (naming the option, in its unit) outside its range."""
    flag = "--" + name.replace("_", "-")
    si = parse_quantity(value, opt.dimension, flag, opt.unit)
    shown = si / _SCALE[opt.unit]
    unit = f" {opt.unit}" if opt.unit else ""
    if opt.low is not None and (shown <= opt.low if opt.low_open else shown < opt.low):
        bound = f"{opt.low:g}{unit if opt.low else ''}"
        raise InputError(f"{flag}: must be {'>' if opt.low_open else '>='} {bound}, got {shown:g}{unit}")
    if opt.high is not None and shown > opt.high:
        raise InputError(f"{flag}: implausibly large ({shown:g}{unit}); at most {opt.high:g}{unit}"
                         + ("" if not opt.unit else f" (a plain number is in {opt.unit})"))
    return si


def _options(fn):
    for name, opt in reversed(list({**MICRO_OPTIONS, **LOADING_OPTIONS}.items())):
        fn = click.option("--" + name.replace("_", "-"), name, default=None, metavar="Q", help=opt.help)(fn)
    return fn


def build_spec(test, profile, seed, values: dict, elastic_only=False, numerics=None,
               **options) -> dict:
    """The run's spec from CLI values (strings with units or None)."""
    micro, loading = {}, {}
    for table, target in ((MICRO_OPTIONS, micro), (LOADING_OPTIONS, loading)):
        for name, opt in table.items():
            if values.get(name) is not None:
                if target is loading:
                    _applies(opt.key, "--" + name.replace("_", "-"), test)
                target[opt.key] = _parse(values[name], opt, name)
    if elastic_only:
        _applies("elastic_only", "--elastic-only", test)
        loading["elastic_only"] = 1.0
    try:
        return scenes.test_spec(test, micro=micro, loading=loading, profile=profile, seed=seed,
                                numerics=numerics, **{k: v for k, v in options.items() if v is not None})
    except InputError as err:
        raise InputError(_as_option(str(err))) from None


def _applies(key: str, flag: str, test: str) -> None:
    """A loading option the test does not read is refused, not silently ignored."""
    if key in KINDS[test].loading:
        return
    users = [k.name for k in KINDS if key in k.loading]
    hint = (" (a UCS test is unconfined: use `slt run biaxial --confining ...`)"
            if key == "confining" and test == "ucs" else "")
    raise InputError(f"{flag} applies to {' and '.join(users)} only, not to {test}{hint}")


def _as_option(message: str) -> str:
    """scenes names spec fields (``micro.porosity``); say the option the user typed instead."""
    for table in (MICRO_OPTIONS, LOADING_OPTIONS):
        for name, opt in table.items():
            for section in ("micro", "loading"):
                field = f"{section}.{opt.key} "
                if message.startswith(field):
                    return f"--{name.replace('_', '-')}: " + message[len(field):]
    return message


def execute(spec, out, timeout):
    """Run one spec; the seam tests and callers swap (runner.run_one).  YADE is checked first,
    so a broken setup (e.g. a wrong SLT_YADE_PYTHONPATH) is a setup error, not a crashed run."""
    from ..engine import runner
    from ..engine.profile import YadeProfile

    profile = YadeProfile.load()
    profile.check()
    return runner.run_one(spec, out, profile=profile, timeout=timeout)


def _estimate(spec: dict, out_dir) -> tuple[float, str]:
    """Seconds the run should take (the cost model's, scaled to the spec's N·L/Rmin)."""
    from ..engine import costs
    return costs.CostModel.from_out_dir(out_dir).run_cost(spec)


def human(props: dict, kinds=KINDS) -> str:
    kind = props["kind"]
    parts = kinds[kind].summary(props)
    head = (f"{kind}: " + ", ".join(parts) + f"  ({props['n_disks']} disks, coordination "
            f"{props['coordination']:.2f}, {props['steps']} steps, {props['wall_time']:.1f} s)")
    return head + f"\nresult: {props['path']}"


@click.command("run")
@click.argument("test", metavar="TEST", type=click.Choice(KINDS.names))
@_options
@click.option("--elastic-only", is_flag=True, help="ucs: stop once E and nu are measured (first damage); fc is then a lower bound")
@click.option("--packing", type=click.Choice(scenes.OPTION_CHOICES["packing"]), default=None,
              help="random (default) or hex: a regular hexagonal lattice of equal disks (ucs, tension, "
                   "biaxial) whose E and nu have a closed form (docs/cbm-on-yade.md)")
@click.option("--brazilian-loading", type=click.Choice(scenes.OPTION_CHOICES["brazilian_loading"]),
              default=None, help=f"brazilian: load the disc by clamped jaws or by two flat walls "
                                 f"(default {scenes.OPTIONS['brazilian_loading']}; docs/cbm-on-yade.md)")
@click.option("--platen-friction", type=float, default=None, metavar="MU",
              help="friction coefficient of the platens (ucs, biaxial) or the Brazilian walls (default 0)")
@click.option("--genesis-friction", type=float, default=None, metavar="MU",
              help="disk friction while the random packing grows (default 0, frictionless genesis; "
                   "docs/cbm-on-yade.md)")
@profile_option()
@seed_option()
@out_option()
@timeout_option
@json_option("Print the macro properties (SI) and the HDF5 path as JSON.")
def run(test, elastic_only, packing, brazilian_loading, platen_friction, genesis_friction, profile, seed,
        out_dir, timeout, as_json, **values):
    """Run one simulated lab test TEST and print its macro properties."""
    from ..engine.parse import macro_properties

    from .. import progress

    spec = build_spec(test, profile, seed, values, elastic_only=elastic_only, packing=packing,
                      brazilian_loading=brazilian_loading, platen_friction=platen_friction,
                      genesis_friction=genesis_friction)
    ensure_folder(out_dir, "--out")
    show = progress.shown(as_json)
    seconds, how = _estimate(spec, out_dir)
    if seconds > LONG_RUN and timeout is None:  # said before it starts, not after hours
        click.echo(f"slt: warning: this {test} run is estimated at {fmt_duration(seconds)} ({how}) and has "
                   "no time limit; Ctrl-C keeps nothing of it, --timeout SECONDS bounds it", err=True)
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
