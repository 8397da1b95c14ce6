"""Figures in the spirit of the paper's figures 10-15, one small PNG per relation (matplotlib, Agg).

Each function takes a plan's results table (and its fit) and writes into ``folder``; it returns the
files it wrote.  Runs that are not ``ok`` are left out; an empty selection writes nothing.  Every
figure names its profile (and seed) in its title and its units on its axes (dimensionless: "-"),
in fonts readable at the saved size (``STYLE``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import equations
from . import fit as fitmod


STYLE = {"font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10, "legend.fontsize": 9,
         "xtick.labelsize": 9, "ytick.labelsize": 9}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(STYLE)
    return plt


def _made_at(frame) -> str:
    """'profile fast, seed 1' from the results table (the runs the figure shows)."""
    parts = []
    for col in ("profile", "seed"):
        if col in frame.columns:
            vals = sorted({str(v) for v in frame[col].dropna()})
            if vals:
                parts.append(f"{col} {'/'.join(vals)}")
    return ", ".join(parts) or "profile unknown"


def _save(fig, folder: Path, name: str, out: list[Path]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    fig.tight_layout()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    fig.savefig(path, dpi=110, bbox_inches="tight", bbox_extra_artists=legends)  # legends placed outside too
    _plt().close(fig)
    out.append(path)


def _legend(ax) -> None:
    """A few entries inside the axes; many beside them, so that they never hide the data."""
    n = len(ax.get_legend_handles_labels()[0])
    if n <= 6:
        ax.legend()
    else:
        leg = ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, ncol=1 if n <= 16 else 2)
        leg.set_in_layout(False)  # tight_layout keeps the axes' size; savefig's "tight" box takes the legend


def _scatter_by(ax, frame, x, y, by, fmt="{}"):
    for key, g in frame.groupby(by, sort=True):
        g = g.sort_values(x)
        ax.plot(g[x], g[y], "o-", ms=4, lw=1, label=fmt.format(*(key if isinstance(key, tuple) else (key,))))


def _fig_coefficient(plt, plan, ok, result, at, folder, out):
    """Plans A and BR: K_D or K_B against Rmax/Rmin, one line per Rmin (table 4)."""
    coef = "K_D" if plan == "A" else "K_B"
    cells = [c for c in result.cells if c.coefficient == coef]
    if not cells:
        return
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for rmin in sorted({c.rmin_mm for c in cells}):
        cs = sorted((c for c in cells if c.rmin_mm == rmin), key=lambda c: c.ratio)
        ax.plot([c.ratio for c in cs], [c.value for c in cs], "o-", ms=4, label=f"Rmin {rmin:g} mm")
    ax.set(xlabel="Rmax/Rmin (-)", ylabel=f"{coef} (-)", title=f"plan {plan}: {coef} (table 4), {at}")
    _legend(ax)
    _save(fig, folder, f"{coef}_vs_ratio.png", out)


def _per_geometry(plt, frame, x, y, labels, folder, name, out):
    """y against x, one line per (Rmin, Rmax/Rmin); ``labels``: xlabel, ylabel, title."""
    fig, ax = plt.subplots(figsize=(5, 3.6))
    _scatter_by(ax, frame, x, y, ["rmin_mm", "ratio"], "Rmin {:g} mm, Rmax/Rmin {:g}")
    ax.set(xlabel=labels[0], ylabel=labels[1], title=labels[2])
    _legend(ax)
    _save(fig, folder, name, out)


def _fig_B(plt, plan, ok, result, at, folder, out):
    g = ok.assign(K_D=ok["sigma_t_MPa"] / (ok["sigma_cn_MPa"] * equations.rr(ok["ratio"])))
    g = g.groupby(["rmin_mm", "ratio", "kk"], as_index=False)["K_D"].mean()
    _per_geometry(plt, g, "kk", "K_D", ("kk = kn/ks (-)", "K_D = σt / (σcn RR) (-)",
                                        f"plan B: K_D vs kk (eq. 9), {at}"), folder, "KD_vs_kk.png", out)


def _fig_C(plt, plan, ok, result, at, folder, out):
    fig, ax = plt.subplots(figsize=(5, 3.6))
    m = np.minimum(ok["sigma_cn_MPa"], ok["tau_cs_MPa"])
    sc = ax.scatter(m, ok["fc_MPa"], c=np.log10(ok["tau_cs_MPa"] / ok["sigma_cn_MPa"]), cmap="viridis")
    fig.colorbar(sc, label="log10(τcs/σcn) (-)")
    ax.set(xlabel="min(σcn, τcs) (MPa)", ylabel="fc (MPa)", title=f"plan C: fc (fig. 10), {at}")
    _save(fig, folder, "fig10_fc_vs_min_strength.png", out)


def _fig_D(plt, plan, ok, result, at, folder, out):
    for y, name, label in (("fc_MPa", "fig11_fc_vs_kk.png", "fc (MPa)"),
                           ("E_GPa", "E_vs_kk.png", "E (GPa)"), ("nu", "nu_vs_kk.png", "ν (-)")):
        sel = ok[np.isfinite(ok[y].astype(float))]
        if len(sel) == 0:
            continue
        fig, ax = plt.subplots(figsize=(5, 3.6))
        # one geometry keeps the figure readable (as the paper's fig. 11): the one run at the most
        # strength ratios, table 3's (0.2 mm, 1.67) first
        counts = sel.groupby(["rmin_mm", "ratio"])["strength_ratio"].nunique()
        best = counts[counts == counts.max()].index
        rmin, ratio = (0.2, 1.67) if (0.2, 1.67) in best else best[0]
        one = sel[(sel.rmin_mm == rmin) & (sel.ratio == ratio)]
        for sr, g in one.groupby("strength_ratio"):
            g = g.sort_values("kk")
            ax.plot(g["kk"], g[y], "o-", ms=4, label=f"τcs/σcn = {sr:g}")
        ax.set(xlabel="kk = kn/ks (-)", ylabel=label,
               title=f"plan D: Rmin {rmin:g} mm, Rmax/Rmin {ratio:g}, {at}")
        _legend(ax)
        _save(fig, folder, name, out)


def _fig_E(plt, plan, ok, result, at, folder, out):
    _per_geometry(plt, ok, "mu", "fc_MPa", ("μ (-)", "fc (MPa)", f"plan E: fc vs μ (fig. 12a), {at}"),
                  folder, "fig12a_fc_vs_mu.png", out)


def _fig_F(plt, plan, ok, result, at, folder, out):
    for y, name, label in (("fc_MPa", "fig12b_fc_vs_Ec.png", "fc (MPa)"),
                           ("E_GPa", "fig13a_E_vs_Ec.png", "E (GPa)"), ("nu", "fig13b_nu_vs_Ec.png", "ν (-)")):
        _per_geometry(plt, ok, "E_c_GPa", y, ("E_c (GPa)", label, f"plan F: vs E_c, {at}"), folder, name, out)


def _fig_shear(plt, plan, ok, result, at, folder, out):
    """Plans G, H, I: from the Mohr-Coulomb envelopes of the fit (cohesion, tan(phi))."""
    env = result.extra.get("mohr_coulomb")
    if env is None or env["c_MPa"].notna().sum() == 0:
        return
    env = env.dropna(subset=["c_MPa"])
    fig, ax = plt.subplots(figsize=(5, 3.6))
    if plan == "G":
        ax.scatter(np.minimum(env["sigma_cn_MPa"], env["tau_cs_MPa"]), env["c_MPa"])
        ax.set(xlabel="min(σcn, τcs) (MPa)", ylabel="c (MPa)", title=f"plan G: cohesion (fig. 14), {at}")
        _save(fig, folder, "fig14_c_vs_min_strength.png", out)
    elif plan == "H":
        env = env.sort_values("mu")
        ax.plot(env["mu"], env["tan_phi"], "o", label="Mohr-Coulomb per mu")
        cells = {c.coefficient: c.value for c in result.cells}
        if {"b_s", "c_s", "d_s"} <= set(cells):
            mu = np.linspace(env["mu"].min(), env["mu"].max(), 100)
            ax.plot(mu, equations.eq26(mu, cells["b_s"], cells["c_s"], cells["d_s"]), "-", label="eq. 26 fit")
        ax.set(xlabel="μ (-)", ylabel="tan φ (-)", title=f"plan H: tan φ vs μ (fig. 15), {at}")
        _legend(ax)
        _save(fig, folder, "fig15_tanphi_vs_mu.png", out)
    else:
        # c and tan(phi) differ in units: one axis each (left MPa, right dimensionless)
        env = env.sort_values("kk")
        lc = ax.plot(env["kk"], env["c_MPa"], "o-", color="C0", label="c")
        ax.set(xlabel="kk = kn/ks (-)", title=f"plan I: c and tan φ vs kk, {at}")
        ax.set_ylabel("c (MPa)", color="C0")
        right = ax.twinx()
        lt = right.plot(env["kk"], env["tan_phi"], "s--", color="C1", label="tan φ")
        right.set_ylabel("tan φ (-)", color="C1")
        ax.legend(lc + lt, [line.get_label() for line in lc + lt])
        _save(fig, folder, "c_tanphi_vs_kk.png", out)


FIGURES = {"A": _fig_coefficient, "BR": _fig_coefficient, "B": _fig_B, "C": _fig_C, "D": _fig_D,
           "E": _fig_E, "F": _fig_F, "G": _fig_shear, "H": _fig_shear, "I": _fig_shear}


def figures(plan: str, frame, result: fitmod.FitResult, folder) -> list[Path]:
    """The plan's figures from its results table and fit, written into ``folder``; the files written."""
    out: list[Path] = []
    ok = frame[frame["status"] == "ok"]
    if len(ok) == 0 or plan not in FIGURES:
        return out
    FIGURES[plan](_plt(), plan, ok, result, _made_at(ok), Path(folder), out)
    return out
