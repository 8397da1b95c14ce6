"""``slt theory``: the representative unit's closed forms (section 1, table 2, table 6) at one θ, kk."""

from __future__ import annotations

import json
import math

import click

from ..options import json_option

from ..errors import InputError
from ..theory import DEFAULT_RATIO, check_inputs, elastic_constants, failure_modes, summary, table6_rows
from ..theory.modes import unit_strength

# (heading, keys) of the readable table; every key is also in --json.
_SECTIONS = (
    ("unit", ("m", "n", "RR")),
    ("tension, eqs. 9-10", ("a_D", "b_D", "c_D", "d_D", "K_D_9", "K_D_10")),
    ("compression, eqs. 12-13", ("a_U", "b_U", "c_U", "d_U", "c_U_y", "d_U_y", "K_N_12", "K_s_13x", "K_s_13y")),
    ("modulus, eqs. 14-16", ("Ex_over_Ec", "Ey_over_Ec", "e_U", "f_U", "g_U", "e_U_x", "f_U_x", "g_U_x")),
    ("Poisson's ratio, eqs. 17-19", ("nu_yx", "nu_xy", "h_U", "h_U_xy")),
    ("shear, eqs. 20-26", ("a_n", "a_s", "b_s", "c_s", "d_s", "a_n_unit", "N_22")),
)


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and math.isinf(v)):
        return "—"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _clean(v):
    """JSON has no inf: an infinite value (no such mode) becomes null."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    return v


def theory_report(theta: float, kk: float, ratio: float, strength_ratio: float | None) -> dict:
    """Everything ``slt theory`` prints, as one dict (closed forms, solver check, table 2 rows)."""
    out = summary(theta, kk, ratio)
    measured = elastic_constants(theta, kk, E_c=1.0, rr=out["RR"])
    out["solver"] = {"Ex_over_Ec": measured["Ex"], "Ey_over_Ec": measured["Ey"],
                     "nu_yx": measured["nu_yx"], "nu_xy": measured["nu_xy"]}
    if strength_ratio is not None:
        rows = failure_modes(theta, kk, ratio, strength_ratio)
        for row in rows:
            check = unit_strength(row["load_case"], theta, kk, ratio, strength_ratio)
            row["solver_strength_over_sigma_cn"] = check["strength_over_sigma_cn"]
            row["solver_failing_contact"] = f"C{check['contact']} {check['kind']}"
        out["strength_ratio"] = strength_ratio
        out["failure_modes"] = rows
    return out


def _print_table6() -> None:
    click.echo("Table 6, theoretical ranges at θ = 30°-45° (computed here) beside the paper's printed ranges")
    click.echo(f"{'coef':<5} {'computed':>15} {'printed theory':>15} {'printed fitted':>15}  forms")
    for coef, row in table6_rows().items():
        lo, hi = row["computed"]
        plo, phi = row["printed"]
        flo, fhi = row["fitted"]
        click.echo(f"{coef:<5} {lo:>7.3f}-{hi:<7.3f} {plo:>7.3g}-{phi:<7.3g} {flo:>7.3g}-{fhi:<7.3g}  "
                   + ", ".join(row["forms"]))


@click.command("theory")
@click.option("--theta", type=float, default=None, help="the unit's angle θ in degrees, 0 < θ < 90 (paper: 30-45)")
@click.option("--kk", type=float, default=None, help="stiffness ratio kn/ks > 0 (paper: 1-11)")
@click.option("--ratio", type=float, default=DEFAULT_RATIO, show_default=True, help="Rmax/Rmin (sets RR = Rmin/L, section 1.2)")
@click.option("--strength-ratio", type=float, default=None,
              help="τcs/σcn: also print each table-2 row's failure mode and strength")
@json_option("One JSON object instead of a table.")
@click.option("--table6", "show_table6", is_flag=True, help="print table 6's theoretical ranges (θ = 30°-45°)")
def theory(theta, kk, ratio, strength_ratio, as_json, show_table6):
    """Section 1 of the paper for one representative unit: m, n, RR, the coefficients of eqs. 9-26,
    E and ν (eqs. 14-18, checked by the unit's own linear solver) and table 2's failure modes.

    Example: slt theory --theta 30 --kk 3.5 --strength-ratio 2.5 --json
    """
    if show_table6:
        if as_json:
            click.echo(json.dumps({k: {"computed": list(v["computed"]), "printed": list(v["printed"]),
                                       "fitted": list(v["fitted"]), "forms": v["forms"]}
                                   for k, v in table6_rows().items()}, indent=2))
        else:
            _print_table6()
        return
    if theta is None or kk is None:
        raise InputError("slt theory needs --theta DEG and --kk KK (or --table6)")
    check_inputs(theta, kk, ratio, strength_ratio)
    out = theory_report(theta, kk, ratio, strength_ratio)
    if as_json:
        click.echo(json.dumps(_clean(out), indent=2))
        return
    click.echo(f"representative unit: θ = {theta:g}°, kk = {kk:g}, Rmax/Rmin = {ratio:g}")
    for heading, keys in _SECTIONS:
        click.echo(f"\n{heading}")
        for key in keys:
            click.echo(f"  {key:<11} {_fmt(out[key])}")
    sv = out["solver"]
    click.echo("\nsolver check (eqs. 1, 2, 4 solved): "
               + ", ".join(f"{k} {_fmt(v)}" for k, v in sv.items()))
    if strength_ratio is not None:
        click.echo(f"\ntable 2 at τcs/σcn = {strength_ratio:g}")
        click.echo(f"  {'row':<4}{'strength':<10}{'criterion':>10}  {'mode':<28}{'/bond':>8}{'/σcn':>8}")
        for row in out["failure_modes"]:
            click.echo(f"  {row['row']:<4}{row['strength']:<10}{_fmt(row['criterion']):>10}  {row['mode']:<28}"
                       f"{_fmt(row['strength_over_bond']):>8}{_fmt(row['strength_over_sigma_cn']):>8}")
