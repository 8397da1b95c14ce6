"""The UCS stress-strain curves of every simulated set, one PNG (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path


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


def ucs_curves(doc: dict, png: Path) -> Path | None:
    """Plot each set's UCS curve with the lab UCS as a line; None (no file) when no set has a curve."""
    curves = []
    for t in doc["trials"]:
        rec = t["runs"].get("ucs")
        if rec and rec["status"] == "ok" and rec.get("path"):
            s = ucs_series(rec["path"])
            if s is not None:
                curves.append((t["name"], *s))
    if not curves:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    final = (doc.get("final") or {}).get("set")
    for name, eps, sig in curves:
        ax.plot(eps * 1e3, sig / 1e6, lw=2.2 if name == final else 1.2,
                label=name + (" (final)" if name == final else ""))
    ax.axhline(doc["lab"]["fc"] / 1e6, color="k", ls="--", lw=1, label=f"lab UCS {doc['lab']['fc'] / 1e6:g} MPa")
    ax.set_xlabel("axial strain (‰)")
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title(f"{doc['name']}: UCS tests, profile {doc['settings']['profile']}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png)
    plt.close(fig)
    return png
