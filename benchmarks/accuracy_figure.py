"""docs/figures/accuracy_vs_time.png: error against CPU seconds per run, one panel per test.

Drawn from benchmarks/accuracy.py's table(): marker = profile, colour = loading rate, hollow = a
time-step safety other than the default, black bar = the seed scatter (mean ± sd over seeds 1-3) of
a profile at the default numerics, placed at that profile's median CPU time.
"""

from __future__ import annotations

import statistics
from pathlib import Path

MARKS = {"smoke": "o", "fast": "s", "paper": "^"}
RATES = {2.0: ("C3", "rate ×2 (50 transits)"), 1.0: ("C0", "rate ×1 (default, 100)"),
         0.5: ("C2", "rate ×½ (200 transits)")}


def _panel(ax, test: str, t: dict, label: str, default_dt: float) -> None:
    for row in t["rows"]:
        if row["error"] is None or not row["cpu_s"]:
            continue
        colour = RATES.get(row["rate_factor"], ("C7", ""))[0]
        face = colour if row["dt_safety"] == default_dt else "none"
        ax.scatter(row["cpu_s"], 100 * row["error"], marker=MARKS.get(row["profile"], "D"), s=55,
                   edgecolors=colour, facecolors=face, linewidths=1.5, zorder=3)
    for profile in ("smoke", "fast"):
        ref = t["refs"][profile][0]
        vals = [r for r in t["rows"] if r["profile"] == profile and r["rate_factor"] == 1.0
                and r["dt_safety"] == default_dt and r["status"] == "ok" and r["value"] and r["cpu_s"]]
        if ref and len(vals) > 1:
            v = [r["value"] for r in vals]
            ax.errorbar(statistics.median(r["cpu_s"] for r in vals) * 1.15, 100 * (statistics.mean(v) / ref - 1),
                        yerr=100 * statistics.stdev(v) / ref, fmt="_", color="k", capsize=5, lw=1.5, zorder=4)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xscale("log")
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    refs = ", ".join(f"{p} {t['refs'][p][0] / 1e6:.2f} MPa" for p in ("smoke", "fast") if t["refs"][p][0])
    ax.set_title(f"{test}: {label}\nrate → 0 reference: {refs or 'not measured'}", fontsize=11)
    ax.set_xlabel("CPU time per run (s, log scale)", fontsize=11)
    ax.set_ylabel("error vs the profile's rate → 0 value (%)", fontsize=11)
    ax.tick_params(labelsize=10)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)


def _legend(ax, default_dt: float, profiles) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], marker=m, ls="", color="0.3", ms=8, label=f"{p} profile")
               for p, m in MARKS.items() if p in profiles]
    handles += [Line2D([], [], marker="o", ls="", color=c, ms=8, label=lab) for c, lab in RATES.values()]
    handles += [Line2D([], [], marker="o", ls="", mfc="none", mec="0.3", ms=8, mew=1.5,
                       label=f"hollow: dt safety ≠ {default_dt:g} (0.5 or 1.0)"),
                Line2D([], [], marker="_", ls="", color="k", ms=12, mew=1.5,
                       label="seed mean ± sd (seeds 1–3)")]
    ax.legend(handles=handles, loc="center", fontsize=11, frameon=False)
    ax.axis("off")
    if "paper" in profiles:
        ax.text(0.5, 0.02, "paper rows are read against the fast reference", ha="center", fontsize=10,
                transform=ax.transAxes)


def figure(tab: dict, path: Path, labels: dict | None = None, default_dt: float = 0.7) -> Path | None:
    """The panel figure of accuracy.table(data); None when no test has a reference yet."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not any(r[0] for t in tab.values() for r in t["refs"].values()):
        return None
    labels = labels or {}
    fig, axes = plt.subplots(2, 3, figsize=(16, 10))
    for ax, test in zip(axes.flat, tab):
        _panel(ax, test, tab[test], labels.get(test, ""), default_dt)
    _legend(axes.flat[-1], default_dt, {r["profile"] for t in tab.values() for r in t["rows"]})
    fig.suptitle("Accuracy against CPU time per run: table 3's model at the smoke and fast profiles, seeds 1–3 "
                 "at the default rate (benchmarks/accuracy.py)", fontsize=13)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
