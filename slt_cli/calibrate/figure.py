"""The calibration report's figures (matplotlib, Agg backend), each one PNG or None when it has nothing to
show: every set's UCS curve (seed 1), the final set's UCS and Brazilian curves on every seed with the lab's
E, UCS and σt, the strength envelope (σ1 against σ3, lab and model with Mohr-Coulomb lines), the σt-fc
trade-off, and the final set's crack patterns (``specimen_figure.draw``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def ucs_series(path) -> tuple | None:
    """(axial_strain, axial_stress) of a finished UCS result, None when the series are not there."""
    import h5py
    try:
        with h5py.File(path, "r") as h5:
            grp = h5.get("series")
            if grp is None or "axial_strain" not in grp or "axial_stress" not in grp:
                return None
            eps, sig = grp["axial_strain"][:], grp["axial_stress"][:]
    except OSError:
        return None
    return (eps, sig) if len(eps) > 1 and len(eps) == len(sig) else None


def _series(path, *names) -> tuple | None:
    import h5py
    try:
        with h5py.File(path, "r") as h5:
            grp = h5.get("series")
            if grp is None or any(n not in grp for n in names):
                return None
            out = tuple(grp[n][:] for n in names)
    except OSError:
        return None
    return out if len(out[0]) > 1 and all(len(x) == len(out[0]) for x in out) else None


def colours(n: int) -> list:
    """n colours that stay apart at any n: the tab10 cycle up to ten, then a continuous map in run order."""
    import matplotlib
    if n <= 10:
        return [matplotlib.colormaps["tab10"](i) for i in range(n)]
    return [matplotlib.colormaps["viridis"](i / (n - 1)) for i in range(n)]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def final_runs(doc: dict, kind: str) -> list[tuple[str, dict]]:
    """(label, record) of the final set's finished runs of ``kind``, seeds in order."""
    fin = (doc.get("final") or {}).get("set")
    trial = next((t for t in doc.get("trials", []) if t["name"] == fin), None)
    return [(lab, r) for lab, r in (trial or {}).get("runs", {}).items()
            if r.get("kind") == kind and r.get("status") == "ok" and r.get("path")]


def ucs_curves(doc: dict, png: Path) -> Path | None:
    """Each set's UCS curve on the first seed (the one every set ran on), the final set bold, the lab UCS as
    a line; None (no file) when no set has a curve."""
    first = doc["settings"]["seeds"][0] if doc["settings"].get("seeds") else doc["settings"].get("seed", 1)
    curves = []
    for t in doc["trials"]:
        rec = next((r for r in t["runs"].values() if r.get("kind") == "ucs" and r["status"] == "ok"
                    and r.get("seed", first) == first), None)
        if rec and rec.get("path"):
            s = ucs_series(rec["path"])
            if s is not None:
                curves.append((t["name"], *s))
    if not curves:
        return None
    plt = _plt()
    many = len(curves) > 10
    fig, ax = plt.subplots(figsize=(8.4 if many else 6.4, 4.6), dpi=120)
    final = (doc.get("final") or {}).get("set")
    for (name, eps, sig), col in zip(curves, colours(len(curves))):
        ax.plot(eps * 1e3, sig / 1e6, lw=2.6 if name == final else 1.1, color="k" if name == final else col,
                zorder=3 if name == final else 2, label=name + (" (final)" if name == final else ""))
    ax.axhline(doc["lab"]["fc"] / 1e6, color="k", ls="--", lw=1, label=f"lab UCS {doc['lab']['fc'] / 1e6:g} MPa")
    ax.set_xlabel("axial strain (‰)")
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title(f"{doc['name']}: UCS test of every set, seed {first}, profile {doc['settings']['profile']}",
                 fontsize=10)
    ax.grid(alpha=0.3)
    if many:  # outside, in columns: a legend of 20 sets inside would hide the curves
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), ncol=1 + len(curves) // 16)
    else:
        ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, png)


def final_curves(doc: dict, png: Path) -> Path | None:
    """The final set's UCS curves on every seed with the lab's E line and UCS, and its Brazilian curves with
    the lab's σt; None when the final set has neither."""
    ucs = [(lab, _series(r["path"], "axial_strain", "axial_stress")) for lab, r in final_runs(doc, "ucs")]
    bra = [(lab, _series(r["path"], "axial_strain", "axial_stress")) for lab, r in final_runs(doc, "brazilian")]
    ucs, bra = [x for x in ucs if x[1]], [x for x in bra if x[1]]
    if not ucs and not bra:
        return None
    plt = _plt()
    panels = [p for p in (("ucs", ucs), ("brazilian", bra)) if p[1]]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.6 * len(panels), 4.4), dpi=120, squeeze=False)
    lab, fin = doc["lab"], doc["final"]
    for ax, (kind, curves) in zip(axes[0], panels):
        top = 0.0
        for (label, (eps, sig)), col in zip(curves, colours(len(curves))):
            ax.plot(eps * 1e3, sig / 1e6, color=col, lw=1.5, label=label)
            top = max(top, float(np.max(eps)) * 1e3)
        if kind == "ucs":
            fc, E = lab["fc"], lab["E"]
            e_end = min(top, fc / E * 1e3)
            ax.plot([0, e_end], [0, E * e_end / 1e3 / 1e6], color="k", ls=":", lw=1.4,
                    label=f"lab E {E / 1e9:g} GPa")
            ax.axhline(fc / 1e6, color="k", ls="--", lw=1, label=f"lab UCS {fc / 1e6:g} MPa")
            ax.set_xlabel("axial strain (‰)")
            ax.set_ylabel("axial stress (MPa)")
            ax.set_title("UCS", fontsize=10)
        else:
            ax.axhline(lab["sigma_t"] / 1e6, color="k", ls="--", lw=1, label=f"lab σt {lab['sigma_t'] / 1e6:g} MPa")
            ax.set_xlabel("diametral strain (‰)")
            ax.set_ylabel("2F/(πDt) (MPa)")
            ax.set_title("Brazilian", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    fig.suptitle(f"{doc['name']}: final set {fin['set']} on every seed, profile {doc['settings']['profile']}",
                 fontsize=11)
    fig.tight_layout()
    return _save(fig, png)


def envelope_points(doc: dict) -> dict | None:
    """The envelope's data (SI): lab (σ3, σ1) pairs (the UCS at σ3 0 and the triaxial peaks), the model's
    mean and half range over the final set's seeds at each σ3, and each side's Mohr-Coulomb (c, φ)."""
    from ..equations import mohr_coulomb_principal
    from ..errors import InputError
    from . import levers as L

    fin, lab = doc.get("final"), doc["lab"]
    if not fin or not lab.get("triaxial"):
        return None
    lab_pts = [(0.0, lab["fc"])] + [(t["confining"], t["peak"]) for t in lab["triaxial"]]
    by_seed = list((fin.get("by_seed") or {}).values())
    model = []
    for s3, name in [(0.0, "fc")] + [(t["confining"], L.triaxial_name(t["confining"])) for t in lab["triaxial"]]:
        got = [s[name] for s in by_seed if s.get(name) is not None]
        if got:
            model.append((s3, float(np.mean(got)), (max(got) - min(got)) / 2, len(got)))
    if len(model) < 2:
        return None

    def fit(pts):
        try:
            return mohr_coulomb_principal([p[0] for p in pts], [p[1] for p in pts])
        except InputError:
            return None
    lab_mc = (lab["c"], lab["phi"]) if "c" in lab and "phi" in lab else fit(lab_pts)
    confined = [m for m in model if m[0] > 0]
    # the model's line through its confined peaks only: the UCS specimen is shorter than the biaxial one
    model_mc = fit(confined) if len(confined) >= 2 else fit(model)
    return {"lab": lab_pts, "model": model, "lab_mc": lab_mc, "model_mc": model_mc,
            "model_mc_from": "biaxial peaks" if len(confined) >= 2 else "UCS and biaxial peaks"}


def envelope(doc: dict, png: Path) -> Path | None:
    """σ1 against σ3: the lab's UCS and triaxial peaks against the final set's (mean, bars: the seeds' range),
    with each side's Mohr-Coulomb line σ1 = 2c tan(45+φ/2) + σ3 tan²(45+φ/2); None without triaxial data."""
    d = envelope_points(doc)
    if d is None:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    s3_top = max(p[0] for p in d["lab"]) * 1.15 / 1e6 or 1.0
    xs = np.linspace(0, s3_top, 50)

    def line(mc, style, colour, who):
        if mc is None:
            return
        c, phi = mc
        n = math.tan(math.pi / 4 + phi / 2)
        ax.plot(xs, (2 * c * n / 1e6) + xs * n * n, ls=style, color=colour, lw=1.2,
                label=f"{who} Mohr-Coulomb: c {c / 1e6:.3g} MPa, φ {math.degrees(phi):.1f}°")
    ax.plot([p[0] / 1e6 for p in d["lab"]], [p[1] / 1e6 for p in d["lab"]], "s", color="k", ms=7,
            mfc="none", mew=1.6, label="lab (UCS and triaxial peaks)", zorder=4)
    seeds = max(m[3] for m in d["model"])
    ax.errorbar([m[0] / 1e6 for m in d["model"]], [m[1] / 1e6 for m in d["model"]],
                yerr=[m[2] / 1e6 for m in d["model"]], fmt="o", color="#d62728", ms=6, capsize=4,
                label=f"model, final set {doc['final']['set']} (mean of {seeds} seed(s); bars: their range)",
                zorder=5)
    line(d["lab_mc"], "--", "k", "lab")
    line(d["model_mc"], "-", "#d62728", f"model ({d['model_mc_from']})")
    ax.set_xlim(left=0)
    ax.set_xlabel("confining stress σ3 (MPa)")
    ax.set_ylabel("peak axial stress σ1 (MPa)")
    ax.set_title(f"{doc['name']}: strength envelope, profile {doc['settings']['profile']}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return _save(fig, png)


def crack_jobs(doc: dict, folder: Path) -> list[tuple[str, str, Path, str]]:
    """The final set's crack patterns to draw (``specimen_figure.draw``): its Brazilian, UCS and each biaxial
    run on its first seed, as (test label, result path, PNG, title)."""
    fin = (doc.get("final") or {}).get("set")
    out = []
    for kind in ("brazilian", "ucs", "biaxial"):
        runs = final_runs(doc, kind)
        first = min((r.get("seed", 1) for _, r in runs), default=None)
        for label, rec in runs:
            if rec.get("seed", first) != first:
                continue
            test = label.split(" seed ")[0]
            name = f"crack_{test.replace('@', '_').replace('.', '_')}.png"
            out.append((label, rec["path"], folder / name,
                        f"{doc['name']}: final set {fin}, {test} seed {rec.get('seed', first)}"))
    return out


def tradeoff(doc: dict, png: Path) -> Path | None:
    """sigma_t error against fc error of every set, coloured by bond range (or by strength ratio when the bond
    range never moved): drawn when a target was given up or traded, to show what the levers traded (None,
    no file, otherwise).  Labels are the sets' names, placed where they overlap no other label."""
    if not any(t["given_up"] or t.get("traded") for t in doc["targets"].values() if not t["met"]):
        return None
    pts = [(t["name"], t["errors"]["sigma_t"] * 100, t["errors"]["fc"] * 100,
            t["micro"]["tau_cs"] / t["micro"]["sigma_cn"], t["micro"].get("bond_range", 0.0)) for t in doc["trials"]
           if "sigma_t" in t["errors"] and "fc" in t["errors"]]
    if not pts:
        return None
    plt = _plt()
    tol = doc["settings"]["tolerance"] * 100
    fig, ax = plt.subplots(figsize=(7.2, 5.0), dpi=120)
    ax.axvspan(-tol, tol, color="g", alpha=0.08)
    ax.axhspan(-tol, tol, color="g", alpha=0.08, label=f"within ±{tol:g}%")
    gammas = {p[4] for p in pts}
    by, what = (4, "bond range γ") if len(gammas) > 1 else (3, "strength ratio τcs/σcn")
    vals = [p[by] for p in pts]
    sc = ax.scatter([p[1] for p in pts], [p[2] for p in pts], c=vals, cmap="viridis", s=42, zorder=3,
                    vmin=min(vals), vmax=max(vals) if max(vals) > min(vals) else min(vals) + 1e-9)
    final = (doc.get("final") or {}).get("set")
    fp = next((p for p in pts if p[0] == final), None)
    if fp:
        ax.scatter([fp[1]], [fp[2]], s=160, facecolors="none", edgecolors="#d62728", lw=1.8, zorder=4,
                   label=f"final set {final}")
    ax.margins(0.12)
    _place_labels(ax, fig, [(p[1], p[2], p[0]) for p in pts])
    fig.colorbar(sc, ax=ax, label=what, pad=0.02)
    ax.set_xlabel("σt error (%)")
    ax.set_ylabel("fc error (%)")
    ax.set_title(f"{doc['name']}: σt against fc over the sets tried, profile {doc['settings']['profile']}"
                 + ("" if len(gammas) > 1 else f" (bond range {next(iter(gammas)):g})"), fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return _save(fig, png)


OFFSETS = [(5, 4), (5, -11), (-5, 4), (-5, -11), (0, 9), (0, -15), (12, -3), (-12, -3)]  # points


def _place_labels(ax, fig, items) -> None:
    """Each label at the first of OFFSETS where its box overlaps no label placed before and stays inside the
    axes (else the first offset, in grey): greedy, enough for a few dozen sets."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    inside = ax.get_window_extent(renderer)
    placed = []
    for x, y, text in items:
        chosen = None
        for dx, dy in OFFSETS:
            ha = "left" if dx > 0 else "right" if dx < 0 else "center"
            a = ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points", fontsize=8, ha=ha,
                            annotation_clip=True)
            box = a.get_window_extent(renderer)
            if not any(box.overlaps(b) for b in placed) and inside.contains(box.x0, box.y0) \
                    and inside.contains(box.x1, box.y1):
                chosen = box
                break
            a.remove()
        if chosen is None:
            a = ax.annotate(text, (x, y), xytext=OFFSETS[0], textcoords="offset points", fontsize=7,
                            color="0.45", annotation_clip=True)
            chosen = a.get_window_extent(renderer)
        placed.append(chosen)


def _save(fig, png: Path) -> Path:
    from ..files import save_figure
    return save_figure(fig, png)
