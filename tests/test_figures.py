"""Every figure of slt fit says its profile and its units, in fonts readable at the saved size."""

from __future__ import annotations

import pytest

from fake_yade import synthetic
from slt_cli.plans import figures, fit


@pytest.mark.parametrize("plan", ["A", "BR", "B", "C", "D", "E", "F", "G", "H", "I"])
def test_figures_name_their_profile_and_units(plan, tmp_path, monkeypatch):
    seen = []
    real = figures._save

    def save(fig, folder, name, out):
        seen.append((name, [(ax.get_title(), ax.get_xlabel(), ax.get_ylabel()) for ax in fig.axes],
                     [t.get_fontsize() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]))
        real(fig, folder, name, out)

    monkeypatch.setattr(figures, "_save", save)
    frame = synthetic.results_frame(plan, noise=0.01, profile="fast")
    written = figures.figures(plan, frame, fit.fit_plan(plan, frame), tmp_path)
    assert seen and len(written) == len(seen)
    for name, axes, legend_sizes in seen:
        main = axes[0]
        assert "profile fast" in main[0] and "seed 1" in main[0], (name, main)
        for title, xlabel, ylabel in axes:
            for label in (xlabel, ylabel):
                assert label == "" or label.endswith(")"), (name, label)  # "(MPa)", "(GPa)", "(-)"
        assert all(s >= 9 for s in legend_sizes), (name, legend_sizes)
    if plan == "I":
        (name, axes, _), = seen
        assert name == "c_tanphi_vs_kk.png" and len(axes) == 2  # c and tan(phi) on their own axes
        assert axes[0][2] == "c (MPa)" and axes[1][2] == "tan φ (-)"


def test_the_sensitivity_pareto_chart_names_its_profile_in_readable_fonts(tmp_path, monkeypatch):
    import json

    import matplotlib.pyplot as plt

    from slt_cli.paths import ROOT
    from slt_cli.plans import sensitivity

    doc = json.loads((ROOT / "docs/figures/sensitivity/effects-smoke.json").read_text())
    shown = []
    monkeypatch.setattr(plt, "close", lambda fig: shown.append(fig))
    assert sensitivity.pareto_chart(doc, tmp_path / "pareto.png").is_file()
    fig, = shown
    assert fig._suptitle.get_text() == "Plackett-Burman screening, profile smoke, seed 1"
    for ax in fig.axes:
        if ax.axison:
            assert ax.get_xlabel().startswith("|standardized effect| t (-)") and ax.xaxis.label.get_fontsize() >= 9
            assert all(t.get_fontsize() >= 9 for t in ax.get_yticklabels())
