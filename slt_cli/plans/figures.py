"""Figures in the spirit of the paper's figures 10-15, one small PNG per relation (matplotlib, Agg).

Each function takes a plan's results table (and its fit) and writes into ``folder``; it returns the
files it wrote.  Runs that are not ``ok`` are left out; an empty selection writes nothing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import fit as fitmod


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, folder: Path, name: str, out: list[Path]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    out.append(path)


def _scatter_by(ax, frame, x, y, by, fmt="{}"):
    for key, g in frame.groupby(by, sort=True):
        g = g.sort_values(x)
        ax.plot(g[x], g[y], "o-", ms=4, lw=1, label=fmt.format(*(key if isinstance(key, tuple) else (key,))))


def figures(plan: str, frame, result: fitmod.FitResult, folder) -> list[Path]:
    plt = _plt()
    folder = Path(folder)
    out: list[Path] = []
    ok = frame[frame["status"] == "ok"]
    if len(ok) == 0:
        return out
    if plan in ("A", "BR"):
        coef = "K_D" if plan == "A" else "K_B"
        cells = [c for c in result.cells if c.coefficient == coef]
        if cells:
            fig, ax = plt.subplots(figsize=(5, 3.6))
            for rmin in sorted({c.rmin_mm for c in cells}):
                cs = sorted((c for c in cells if c.rmin_mm == rmin), key=lambda c: c.ratio)
                ax.plot([c.ratio for c in cs], [c.value for c in cs], "o-", ms=4, label=f"Rmin {rmin:g} mm")
            ax.set(xlabel="Rmax/Rmin", ylabel=coef, title=f"plan {plan}: {coef} (table 4)")
            ax.legend(fontsize=6)
            _save(fig, folder, f"{coef}_vs_ratio.png", out)
    elif plan == "B":
        g = ok.assign(K_D=ok["sigma_t_MPa"] / (ok["sigma_cn_MPa"] / (1 + ok["ratio"])))
        g = g.groupby(["rmin_mm", "ratio", "kk"], as_index=False)["K_D"].mean()
        fig, ax = plt.subplots(figsize=(5, 3.6))
        _scatter_by(ax, g, "kk", "K_D", ["rmin_mm", "ratio"], "Rmin {:g}, ratio {:g}")
        ax.set(xlabel="kn/ks", ylabel="sigma_t / (sigma_cn RR)", title="plan B: K_D vs kk (eq. 9)")
        ax.legend(fontsize=5, ncol=2)
        _save(fig, folder, "KD_vs_kk.png", out)
    elif plan == "C":
        fig, ax = plt.subplots(figsize=(5, 3.6))
        m = np.minimum(ok["sigma_cn_MPa"], ok["tau_cs_MPa"])
        sc = ax.scatter(m, ok["fc_MPa"], c=np.log10(ok["tau_cs_MPa"] / ok["sigma_cn_MPa"]), cmap="viridis")
        fig.colorbar(sc, label="log10 tau_cs/sigma_cn")
        ax.set(xlabel="min(sigma_cn, tau_cs) / MPa", ylabel="fc / MPa", title="plan C: fc (fig. 10)")
        _save(fig, folder, "fig10_fc_vs_min_strength.png", out)
    elif plan == "D":
        for y, name, label in (("fc_MPa", "fig11_fc_vs_kk.png", "fc / MPa"),
                               ("E_GPa", "E_vs_kk.png", "E / GPa"), ("nu", "nu_vs_kk.png", "nu")):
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
                ax.plot(g["kk"], g[y], "o-", ms=4, label=f"tau_cs/sigma_cn = {sr:g}")
            ax.set(xlabel="kn/ks", ylabel=label, title=f"plan D: {label} vs kk (Rmin {rmin:g} mm, ratio {ratio:g})")
            ax.legend(fontsize=6)
            _save(fig, folder, name, out)
    elif plan == "E":
        fig, ax = plt.subplots(figsize=(5, 3.6))
        _scatter_by(ax, ok, "mu", "fc_MPa", ["rmin_mm", "ratio"], "Rmin {:g}, ratio {:g}")
        ax.set(xlabel="mu", ylabel="fc / MPa", title="plan E: fc vs mu (fig. 12a)")
        ax.legend(fontsize=6)
        _save(fig, folder, "fig12a_fc_vs_mu.png", out)
    elif plan == "F":
        for y, name, label in (("fc_MPa", "fig12b_fc_vs_Ec.png", "fc / MPa"),
                               ("E_GPa", "fig13a_E_vs_Ec.png", "E / GPa"), ("nu", "fig13b_nu_vs_Ec.png", "nu")):
            fig, ax = plt.subplots(figsize=(5, 3.6))
            _scatter_by(ax, ok, "E_c_GPa", y, ["rmin_mm", "ratio"], "Rmin {:g}, ratio {:g}")
            ax.set(xlabel="E_c / GPa", ylabel=label, title=f"plan F: {label} vs E_c")
            ax.legend(fontsize=5, ncol=2)
            _save(fig, folder, name, out)
    elif plan in ("G", "H", "I"):
        env = result.extra.get("mohr_coulomb")
        if env is None or env["c_MPa"].notna().sum() == 0:
            return out
        env = env.dropna(subset=["c_MPa"])
        fig, ax = plt.subplots(figsize=(5, 3.6))
        if plan == "G":
            ax.scatter(np.minimum(env["sigma_cn_MPa"], env["tau_cs_MPa"]), env["c_MPa"])
            ax.set(xlabel="min(sigma_cn, tau_cs) / MPa", ylabel="c / MPa", title="plan G: cohesion (fig. 14)")
            _save(fig, folder, "fig14_c_vs_min_strength.png", out)
        elif plan == "H":
            env = env.sort_values("mu")
            ax.plot(env["mu"], env["tan_phi"], "o", label="Mohr-Coulomb per mu")
            cells = {c.coefficient: c.value for c in result.cells}
            if {"b_s", "c_s", "d_s"} <= set(cells):
                mu = np.linspace(env["mu"].min(), env["mu"].max(), 100)
                ax.plot(mu, fitmod.eq26(mu, cells["b_s"], cells["c_s"], cells["d_s"]), "-", label="eq. 26 fit")
            ax.set(xlabel="mu", ylabel="tan(phi)", title="plan H: tan(phi) vs mu (fig. 15)")
            ax.legend(fontsize=7)
            _save(fig, folder, "fig15_tanphi_vs_mu.png", out)
        else:
            env = env.sort_values("kk")
            ax.plot(env["kk"], env["c_MPa"], "o-", label="c / MPa")
            ax.plot(env["kk"], env["tan_phi"] * 10, "s-", label="10 tan(phi)")
            ax.set(xlabel="kn/ks", title="plan I: c and tan(phi) vs kk")
            ax.legend(fontsize=7)
            _save(fig, folder, "c_tanphi_vs_kk.png", out)
    return out
