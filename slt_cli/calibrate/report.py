"""Human-readable text of a calibration: MPa, GPa and mm, coefficients with their table cells."""

from __future__ import annotations

import textwrap

from ..units import fmt_gpa, fmt_mm, fmt_mpa
from .analytic import AnalyticResult


def _g(x: float) -> str:
    return f"{x:.4g}"


def describe_lookup(d: dict) -> str:
    """'a_U 1.636 (table 8, linear in Rmin: 0.15 mm 1.723, 0.3 mm 1.461)' from a Lookup.as_dict()."""
    cells = d["cells"]
    table = cells[0].get("table", "?")
    sr = d.get("query", {}).get("strength_ratio")
    at = f", strength ratio {sr:g}" if sr is not None else ""
    if d["method"] == "exact":
        return f"{d['coefficient']} {_g(d['value'])} (table {table}{at})"
    ratios = {c.get("ratio") for c in cells}

    def where(c):
        col = f" ratio {_g(c['ratio'])}" if len(ratios) > 1 or d["method"] == "nearest cell" else ""
        return f"{_g(c['rmin_mm'])} mm{col} {_g(c['value'])}" if "rmin_mm" in c else f"{col.strip()} {_g(c['value'])}"

    parts = ", ".join(where(c) for c in cells)
    return f"{d['coefficient']} {_g(d['value'])} (table {table}{at}, {d['method']}: {parts})"


def _coef_line(prov: dict) -> str:
    return "; ".join(describe_lookup(v) for v in prov.get("coefficients", {}).values())


def _pct(rel: float | None) -> str:
    return "" if rel is None else f"{rel * 100:+.1f}%"


def _fmt_q(name: str, x: float | None) -> str:
    if x is None:
        return "-"
    if name == "E_c":
        return fmt_gpa(x)
    if "sigma" in name or "tau" in name:
        return fmt_mpa(x)
    return f"{x:.4g}"


def _start_lines(r: AnalyticResult) -> list[str]:
    """What the simulation starts from: the candidates after the bond range's rescaling."""
    st = r.start
    if not st:
        return []
    g = st["bond_range"]
    if not g:
        return [f"  the simulation ({st['profile']} profile) starts from these sets, bond range 0"]
    f = st["factors"]
    head = (f"the simulation ({st['profile']} profile) starts at bond range {g:g}: the tables hold bond range 0, "
            f"so the strengths are divided by the measured map's sigma_t x{f['sigma_t']:.3g} (eq. 11's set) or "
            f"fc x{f['fc']:.3g} (the others) and E_c by E x{f['E']:.3g}:")
    out = textwrap.wrap(head, width=100, initial_indent="  ", subsequent_indent="    ")
    for name, m in st["sets"].items():
        out.append(f"    {name:<9} sigma_cn {fmt_mpa(m['sigma_cn']):>11}  tau_cs {fmt_mpa(m['tau_cs']):>11}  "
                   f"E_c {fmt_gpa(m['E_c'])}")
    return out


def render(result: AnalyticResult, comparison: dict | None = None) -> str:
    r, p = result, result.provenance
    out = [f"{r.name}: analytic calibration (tables: {r.tables})",
           f"  step 1  Rmin {fmt_mm(r.rmin)}, Rmax/Rmin {r.ratio:g} (RR = {r.RR:.4f})",
           f"  step 2  kk    {r.kk:.3f}       eq. 19, h_U {r.h_u:.4g} = mean of {_coef_line(p['kk'])}",
           f"  step 3  E_c   {fmt_gpa(r.E_c)}  eq. 16, {_coef_line(p['E_c'])}",
           f"  step 4  mu    {r.mu:g}",
           "  step 5  bond strengths (candidates):"]
    for c in r.candidates:
        pred = c.predicted.get("sigma_t")
        pred_txt = f", predicts sigma_t {fmt_mpa(pred, 2)} (eq. 11)" if pred is not None else ""
        out.append(f"    {c.name:<9} sigma_cn {fmt_mpa(c.sigma_cn):>11}  tau_cs {fmt_mpa(c.tau_cs):>11}  "
                   f"{c.label}{pred_txt}")
        out.append(f"              from {_coef_line(p[c.name])}")
    for name, why in r.unavailable.items():
        out.append(f"    {name:<9} not available: {why}")
    out += _start_lines(r)
    if comparison:
        out.append("  compared with the paper (section 4, table 14):")
        out.append(f"    {'quantity':<28}{'ours':>14}{'paper':>14}{'diff':>9}")
        for row in comparison["rows"]:
            q = row["quantity"]
            out.append(f"    {q:<28}{_fmt_q(q, row['ours']):>14}{_fmt_q(q, row['paper']):>14}"
                       f"{_pct(row['rel_diff']):>9}")
    for w in r.warnings + r.reach:
        out.append(textwrap.fill(f"warning: {w}", width=100, initial_indent="  ", subsequent_indent="    "))
    notes = list(r.notes) + (comparison["notes"] if comparison else [])
    out.append("  notes:")
    for n in notes:
        out.append(textwrap.fill(n, width=100, initial_indent="    - ", subsequent_indent="      "))
    return "\n".join(out)
