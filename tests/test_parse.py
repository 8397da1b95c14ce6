"""macro_properties on canned result files written here with h5py (known peaks, known E and nu)."""

import json
import math

import h5py
import numpy as np
import pytest

from slt_cli.engine.parse import elastic_window, macro_properties
from slt_cli.errors import ParseError


def write(path, kind, series, status="ok", reason="", loading=None, specimen=None, **attrs):
    spec = {"kind": kind, "loading": loading or {}}
    with h5py.File(path, "w") as f:
        f.attrs.update(status=status, reason=reason, kind=kind, spec=json.dumps(spec), steps=1234,
                       wall_time=5.0, run_key="k", seed=1, dt=1e-8, yade_version="2023.02a",
                       template_hash="h", **attrs)
        g = f.create_group("series")
        for k, v in series.items():
            g.create_dataset(k, data=np.asarray(v, dtype="f8"))
        s = f.create_group("specimen")
        s.attrs.update(dict(n_disks=400, n_bonds=900, coordination=4.5, **(specimen or {})))
    return path


def ucs_curve(E=5e9, nu=0.2, fc=30e6, n=200):
    # linear to 80% of fc, then a parabolic cap to the peak, then a drop
    eps = np.linspace(0, 1.6 * fc / E, n)
    sig = np.where(eps < 0.8 * fc / E, E * eps, 0.0)
    e0 = 0.8 * fc / E
    cap = 0.8 * fc + 0.2 * fc * (1 - ((eps - 1.2 * fc / E) / (0.4 * fc / E)) ** 2)
    sig = np.where(eps >= e0, cap, sig)
    bulk = 0.9 * eps  # the bulk strain is smaller than the platen strain (contact compliance)
    lat = -nu * bulk
    return eps, sig, bulk, lat


def test_ucs_peak_E_nu(tmp_path):
    eps, sig, bulk, lat = ucs_curve()
    p = write(tmp_path / "r.h5", "ucs", {"axial_strain": eps, "axial_stress": sig, "lateral_strain": lat,
                                          "axial_strain_bulk": bulk})
    m = macro_properties(p)
    assert m["status"] == "ok" and m["kind"] == "ucs"
    assert m["fc"] == pytest.approx(30e6, rel=2e-3)
    assert m["E"] == pytest.approx(5e9, rel=1e-6)          # secant 20-50% on the platen strain
    assert m["E_bulk"] == pytest.approx(5e9 / 0.9, rel=1e-6)
    assert m["nu"] == pytest.approx(0.2, rel=1e-6)
    assert m["coordination"] == 4.5 and m["n_disks"] == 400 and m["steps"] == 1234


def test_ucs_window_ignores_post_peak(tmp_path):
    # post-peak drop passing through 20-50% of the peak again must not enter the E window
    eps = np.array([0, 1, 2, 3, 4, 5, 6, 7.0]) * 1e-3
    sig = np.array([0, 10, 20, 30, 40, 25, 10, 5.0]) * 1e6
    w = elastic_window(sig, eps)
    assert w["E"] == pytest.approx(1e10)


def test_tension_and_brazilian(tmp_path):
    s = np.array([0, 2e6, 4e6, 5.5e6, 3e6])
    m = macro_properties(write(tmp_path / "t.h5", "tension", {"axial_stress": s}))
    assert m["sigma_t"] == 5.5e6
    F = np.array([0, 1e4, 3e4, 7e4, 2e4])
    m = macro_properties(write(tmp_path / "b.h5", "brazilian", {"force": F, "axial_stress": F},
                               specimen={"diameter": 0.05}))
    assert m["sigma_t"] == pytest.approx(2 * 7e4 / (math.pi * 0.05))
    assert m["force_peak"] == 7e4


def test_shear_and_biaxial(tmp_path):
    tau = np.array([0, 5e6, 9e6, 8e6])
    sig = np.array([2e6, 2.01e6, 1.98e6, 2e6])
    m = macro_properties(write(tmp_path / "s.h5", "shear", {"shear_stress": tau, "normal_stress": sig},
                               loading={"normal_stress": 2e6}))
    assert m["tau_peak"] == 9e6 and m["normal_stress"] == 2e6 and m["normal_stress_at_peak"] == 1.98e6
    s1 = np.array([1e6, 30e6, 71e6, 60e6])
    m = macro_properties(write(tmp_path / "x.h5", "biaxial", {"axial_stress": s1, "lateral_stress": [1e6] * 4},
                               loading={"confining": 1e6}))
    assert m["peak_deviator"] == 70e6 and m["sigma1_peak"] == 71e6 and m["confining"] == 1e6


def test_failed_run_gives_status_and_reason(tmp_path):
    p = write(tmp_path / "f.h5", "ucs", {"axial_stress": [0.0]}, status="failed",
              reason="diverged: NaN position of disk 3 at step 10")
    m = macro_properties(p)
    assert m["status"] == "failed" and "NaN position" in m["reason"]
    assert "fc" not in m


def test_missing_and_corrupt_files_name_the_file(tmp_path):
    with pytest.raises(ParseError, match="nothere.h5"):
        macro_properties(tmp_path / "nothere.h5")
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not an hdf5 file at all")
    with pytest.raises(ParseError, match="bad.h5"):
        macro_properties(bad)
    p = write(tmp_path / "noseries.h5", "ucs", {"axial_stress": [1.0, 2.0]})
    with pytest.raises(ParseError, match="axial_strain"):
        macro_properties(p)


def damaged_curve(E=5e9, nu=0.2, fc=30e6, s_break=0.3, E_d=2.5e9, nu_d=1.0, n=401):
    """A UCS curve elastic (E, nu) up to s_break * fc, where bonds start to break; beyond, the
    increments soften to E_d and dilate at nu_d (a spalling edge), then a drop after the peak.
    Platen strain eps, bulk strain 0.9 eps, lateral = -nu * bulk while intact."""
    s = np.concatenate([np.linspace(0, fc, n), [0.8 * fc, 0.5 * fc]])
    sb = s_break * fc
    rise = np.minimum(s, sb) / E + np.maximum(s - sb, 0) / E_d
    eps = np.concatenate([rise[:n], rise[n - 1] + np.array([1e-4, 2e-4])])
    bulk = 0.9 * eps
    lat = -nu * 0.9 * np.minimum(eps, sb / E) - nu_d * 0.9 * np.maximum(eps - sb / E, 0)
    broken = np.where(s > sb, np.ceil((s - sb) / fc * 100), 0.0)
    broken[n:] = broken[n - 1] + np.array([5, 10])
    return eps, s, bulk, lat, broken


def test_elastic_window_ends_before_the_first_break():
    """Independent truth: the curve is elastic below the first break, so E, E_bulk and nu are the
    elastic constants exactly; the 20-50% window would mix in the damaged part (closed form)."""
    E, nu, E_d, nu_d, fc = 5e9, 0.2, 2.5e9, 1.0, 30e6
    sb = 0.301  # between two samples (every fc / 400): the last intact one is at 0.3 fc
    eps, s, bulk, lat, broken = damaged_curve(E, nu, fc, sb, E_d, nu_d)
    w = elastic_window(s, eps, lat, bulk, broken=broken)
    assert w["E_window_top"] == pytest.approx(0.3, abs=1e-12)
    assert w["E"] == pytest.approx(E, rel=1e-9)
    assert w["E_bulk"] == pytest.approx(E / 0.9, rel=1e-9)
    assert w["nu"] == pytest.approx(nu, rel=1e-9)
    # the old window [0.2, 0.5]: de = (sb - 0.2) fc / E + (0.5 - sb) fc / E_d, nu weighted the same way
    old = elastic_window(s, eps, lat, bulk)
    de_el, de_d = (sb - 0.2) * fc / E, (0.5 - sb) * fc / E_d
    assert old["E"] == pytest.approx(0.3 * fc / (de_el + de_d), rel=1e-9)
    assert old["nu"] == pytest.approx((nu * de_el + nu_d * de_d) / (de_el + de_d), rel=1e-9)
    assert old["E_window_top"] == 0.5


def test_elastic_window_unbroken_is_todays_window_exactly(tmp_path):
    """No break before 50% of the peak (or no counts at all): the numbers of the 20-50% window, to the bit."""
    eps, sig, bulk, lat = ucs_curve()
    plain = elastic_window(sig, eps, lat, bulk)
    for broken in (np.zeros_like(sig), np.where(sig >= 0.6 * sig.max(), 3.0, 0.0)):
        assert elastic_window(sig, eps, lat, bulk, broken=broken) == plain
    assert plain["E_window_top"] == 0.5 and plain["E"] == pytest.approx(5e9, rel=1e-6)
    p = write(tmp_path / "r.h5", "ucs", {"axial_strain": eps, "axial_stress": sig, "lateral_strain": lat,
                                          "axial_strain_bulk": bulk, "broken_normal": np.zeros_like(sig),
                                          "broken_shear": np.where(sig >= 0.6 * sig.max(), 1.0, 0.0)})
    m = macro_properties(p)
    assert all(m[k] == plain[k] for k in ("E", "nu", "E_bulk", "E_window_top"))


def test_elastic_window_ignores_breaks_below_it_and_keeps_a_minimum_width(tmp_path):
    E, nu, fc = 5e9, 0.2, 30e6
    eps, s, bulk, lat, _ = damaged_curve(E, nu, fc, s_break=0.9)
    # one stray bond broken at 5% of the peak, none after it until 90%: ignored (below the window)
    stray = np.where(s > 0.05 * fc, 1.0, 0.0)
    w = elastic_window(s, eps, lat, bulk, broken=stray)
    assert w["E_window_top"] == 0.5 and w["E"] == pytest.approx(E, rel=1e-9)
    # the first break at 22.1% of the peak: the window moves down to keep 5% (17-22%), still elastic
    eps, s, bulk, lat, broken = damaged_curve(E, nu, fc, s_break=0.221)
    w = elastic_window(s, eps, lat, bulk, broken=broken)
    assert w["E_window_top"] == pytest.approx(0.22, abs=1e-12)
    assert w["E"] == pytest.approx(E, rel=1e-9) and w["nu"] == pytest.approx(nu, rel=1e-9)
    # a break seen above 20% whose last intact sample is below 15% (coarse samples): no clean window
    # above the seating toe (10%), so the whole 20-50% window is kept
    sig = np.array([0, 0.12, 0.3, 0.6, 1.0, 0.7]) * fc
    eps = sig / E
    coarse = np.array([0, 0, 1, 2, 5, 9.0])
    assert elastic_window(sig, eps, broken=coarse) == elastic_window(sig, eps)
    # through the parser: the counts are read from /series (both modes summed)
    eps, s, bulk, lat, _ = damaged_curve(E, nu, fc, s_break=0.9)
    p = write(tmp_path / "r.h5", "ucs", {"axial_strain": eps, "axial_stress": s, "lateral_strain": lat,
                                          "axial_strain_bulk": bulk, "broken_normal": np.zeros_like(s),
                                          "broken_shear": np.where(s > 0.4 * fc, 1.0, 0.0)})
    m = macro_properties(p)
    assert m["E_window_top"] == pytest.approx(0.4, abs=1e-12) and m["nu"] == pytest.approx(nu, rel=1e-9)
