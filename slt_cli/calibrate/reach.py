"""What the model reaches: fc/sigma_t, and the factors sigma_t, fc and E take, against the bond range gamma.

The measured map is tables/yade/reach/bond_range.csv (written by benchmarks/strength_ratio_map.py from runs
of table 3's model on two or more seeds per profile; docs/strength-ratio.md).  A lever is used only when
the rock needs it: ``choose`` gives gamma 0 while the lab's fc/sigma_t is within the plain CBM's reach,
else the smallest measured-or-interpolated gamma whose fc/sigma_t reaches the lab's (bonds per disk, and
with them the run time, grow with gamma), else the gamma of the largest ratio measured.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from functools import lru_cache

from ..paths import YADE_TABLES

MAP = YADE_TABLES / "reach" / "bond_range.csv"
# the strength ratio tau_cs/sigma_cn of the map's rows the calibration starts from (the middle of the
# solver's STRENGTH_RATIO; fc/sigma_t moves with it at gamma > 0, the solver's lever takes that up)
START_RATIO = 2.0
FALLBACK = {"paper": ("fast", "smoke"), "fast": ("fast", "smoke"), "smoke": ("smoke", "fast")}


@dataclass(frozen=True)
class Choice:
    gamma: float
    ratio: float          # the map's fc/sigma_t at gamma (seed mean, START_RATIO)
    largest: float        # the largest fc/sigma_t the map holds at the profile (any gamma, any strength ratio)
    largest_gamma: float
    profile: str          # the map's profile the numbers come from
    reachable: bool       # the lab's ratio is within the map's reach

    def note(self, lab_ratio: float) -> str:
        if self.gamma == 0:
            return f"the lab's fc/sigma_t {lab_ratio:.3g} is within the plain contact-bond model's reach: bond range 0"
        verb = "reaches" if self.reachable else "falls short of"
        return (f"the lab's fc/sigma_t {lab_ratio:.3g} needs a bond range: gamma {self.gamma:.3g} "
                f"{verb} it (fc/sigma_t {self.ratio:.3g} at {self.profile}, seed mean; the largest measured is "
                f"{self.largest:.3g} at gamma {self.largest_gamma:g}; {MAP.parent.name}/{MAP.name})")


def _rows() -> tuple:
    return _read(MAP)


@lru_cache(maxsize=None)
def _read(path) -> tuple:
    if not path.is_file():
        return ()
    with path.open() as f:
        return tuple({k: _value(v) for k, v in r.items() if v != ""} for r in csv.DictReader(f))


def _value(v: str):
    """A number, or the text of a label column (profile, where a column came from)."""
    try:
        return float(v)
    except ValueError:
        return v


def rows(profile: str, ratio: float | None = START_RATIO) -> tuple[str, list[dict]]:
    """The map's rows (sorted by gamma) of ``profile`` or its fallback, at strength ratio ``ratio`` (None: all)."""
    for p in FALLBACK.get(profile, (profile,)):
        got = [r for r in _rows() if r["profile"] == p and (ratio is None or r["strength_ratio"] == ratio)]
        if got:
            return p, sorted(got, key=lambda r: r["bond_range"])
    return profile, []


def _interp(rs: list[dict], gamma: float, key: str, log: bool = True) -> float:
    g = [r["bond_range"] for r in rs]
    v = [math.log(r[key]) if log else r[key] for r in rs]
    if gamma <= g[0]:
        x = v[0]
    elif gamma >= g[-1]:
        x = v[-1]
    else:
        k = next(i for i in range(1, len(g)) if g[i] >= gamma)
        t = (gamma - g[k - 1]) / (g[k] - g[k - 1])
        x = v[k - 1] + t * (v[k] - v[k - 1])
    return math.exp(x) if log else x


def factors(gamma: float, profile: str) -> dict:
    """sigma_t, fc and E at gamma over their values at gamma 0 (interpolated in ln between measured rows);
    1.0 each when the map has no rows (the tables' own gamma 0)."""
    _, rs = rows(profile)
    if not rs or gamma <= 0:
        return {"sigma_t": 1.0, "fc": 1.0, "E": 1.0}
    return {k: _interp(rs, gamma, f"{k}_factor") for k in ("sigma_t", "fc", "E")}


def profile_shift(gamma: float, cheap: str, target: str) -> dict:
    """How a bond range changes one profile's values against another's: per quantity (sigma_t, fc, E, nu),
    its factor at gamma over gamma 0 at ``target`` divided by the same at ``cheap`` (1 at gamma 0 and where
    either profile's map lacks rows).  A gamma-0 bias between the two times this is the bias at gamma."""
    out = {"sigma_t": 1.0, "fc": 1.0, "E": 1.0, "nu": 1.0}
    (pc, rc), (pt, rt) = rows(cheap), rows(target)
    if gamma <= 0 or not rc or not rt or pc == pt:
        return out

    def at(g):  # the shift at a gamma the target profile measured
        fc, ft = factors(g, cheap), factors(g, target)
        nu = (_interp(rt, g, "nu") / rt[0]["nu"]) / (_interp(rc, g, "nu") / rc[0]["nu"])
        return {**{k: ft[k] / fc[k] for k in fc}, "nu": nu}
    # ln-interpolated between the target's own gammas only: the larger profile's map is the sparser one
    pts = [{"bond_range": r["bond_range"], **at(r["bond_range"])} for r in rt]
    return {k: _interp(pts, gamma, k) for k in out}


def choose(lab_ratio: float, profile: str, plain_reach: float) -> Choice:
    """The bond range a lab fc/sigma_t calls for (see the module docstring); plain_reach: the largest
    fc/sigma_t the plain CBM reaches over the strength ratios at gamma 0."""
    p, rs = rows(profile)
    every = rows(profile, None)[1]
    if not rs:
        return Choice(0.0, float("nan"), float("nan"), 0.0, p, lab_ratio <= plain_reach)
    top = max(every, key=lambda r: r["fc_over_sigma_t"])
    largest, largest_gamma = top["fc_over_sigma_t"], top["bond_range"]
    if lab_ratio <= plain_reach:
        return Choice(0.0, rs[0]["fc_over_sigma_t"], largest, largest_gamma, p, True)
    grid = [k * 0.05 for k in range(int(rs[-1]["bond_range"] / 0.05) + 1)]
    for g in grid:
        q = _interp(rs, g, "fc_over_sigma_t")
        if q >= lab_ratio:
            return Choice(round(g, 2), q, largest, largest_gamma, p, True)
    best = max(rs, key=lambda r: r["fc_over_sigma_t"])
    return Choice(best["bond_range"], best["fc_over_sigma_t"], largest, largest_gamma, p, False)


def cost_factor(gamma: float, profile: str) -> float:
    """A run's wall time at gamma over gamma 0's (the map's Brazilian and UCS pairs, ln-interpolated);
    1.0 without a map."""
    _, rs = rows(profile)
    rs = [r for r in rs if "cost_factor" in r]
    return _interp(rs, gamma, "cost_factor") if rs and gamma > 0 else 1.0


def largest_gamma(profile: str) -> float:
    """The longest bond range the map holds (the calibration's lever stays within what was measured)."""
    _, rs = rows(profile, None)
    return max((r["bond_range"] for r in rs), default=0.0)


# --- fc/sigma_t against the strength ratio at gamma 0 ---------------------------------------------------

# tables/yade/reach/strength_ratio.csv (benchmarks/research/strength_ratio_jacobian.py, from the committed
# runs; docs/strength-ratio-jacobian.md): per profile and tau_cs/sigma_cn, fc and sigma_t at a fixed sigma_cn
# over their values at ratio 3, and fc/sigma_t's factor
RATIO_CURVE = YADE_TABLES / "reach" / "strength_ratio.csv"
FLAT = 0.03  # ln: fc/sigma_t within this of the curve's bottom (top) counts as its flat foot (plateau)
SLOPE_SPAN = 2 ** 0.5  # the seeded slopes are chords over ratio / SLOPE_SPAN .. ratio x SLOPE_SPAN


@dataclass(frozen=True)
class RatioRelation:
    """fc/sigma_t against tau_cs/sigma_cn as measured at gamma 0: flat at the foot (the Brazilian and the UCS
    both follow tau_cs), rising on a branch (sigma_t follows sigma_cn, fc still tau_cs), flat at the top."""
    profile: str
    ratios: tuple
    fc: tuple             # fc factor (fixed sigma_cn) at each ratio
    sigma_t: tuple        # sigma_t factor

    def ln(self, key: str, ratio: float) -> float:
        """ln of the fc or sigma_t factor at ``ratio`` (ln-interpolated in the ratio)."""
        return float(_lnterp(self.ratios, [math.log(v) for v in getattr(self, key)], ratio))

    def factor(self, ratio: float) -> float:
        """fc/sigma_t at ``ratio`` over its value at the top (ln-interpolated)."""
        return math.exp(self.ln("fc", ratio) - self.ln("sigma_t", ratio))

    def slopes(self, ratio: float) -> dict:
        """d ln fc and d ln sigma_t / d ln ratio at a fixed sigma_cn near ``ratio``: the chord over a factor
        SLOPE_SPAN either side (an iteration's step in the ratio), within the measured ratios."""
        a = max(self.ratios[0], min(ratio, self.ratios[-1]) / SLOPE_SPAN)
        b = min(self.ratios[-1], max(ratio, self.ratios[0]) * SLOPE_SPAN)
        return self.chord(a, b)

    def chord(self, a: float, b: float) -> dict:
        """d ln fc and d ln sigma_t / d ln ratio from ratio a to b (0 for a = b)."""
        if abs(math.log(b / a)) < 1e-9:
            return {"fc": 0.0, "sigma_t": 0.0}
        return {k: (self.ln(k, b) - self.ln(k, a)) / math.log(b / a) for k in ("fc", "sigma_t")}

    def _envelope(self) -> list[float]:
        """The largest non-decreasing curve under fc/sigma_t's factor (the branch the ratio can climb)."""
        q = [self.factor(r) for r in self.ratios]
        return [min(q[i:]) for i in range(len(q))]

    def branch(self, lo: float) -> tuple[float, float]:
        """(foot, top): the ratios, from ``lo`` up, where the rising branch starts and ends."""
        rs = [r for r in self.ratios if r >= lo] or [self.ratios[-1]]
        env = self._envelope()[len(self.ratios) - len(rs):]
        foot = max(r for r, e in zip(rs, env) if math.log(e / env[0]) <= FLAT)
        top = min(r for r, e in zip(rs, env) if math.log(env[-1] / e) <= FLAT / 3)
        return foot, max(foot, top)

    def ratio_for(self, ratio: float, change: float, lo: float = 0.0) -> float | None:
        """The ratio where fc/sigma_t is exp(change) times that at ``ratio``, on the rising branch (its foot
        or top when the change goes beyond them); None when the branch holds no ratio in that direction (the
        foot asked to fall further, the top to rise): there the ratio does not move fc/sigma_t."""
        foot, top = self.branch(lo)
        want = math.log(self.factor(ratio)) + change
        rs = [r for r in self.ratios if foot <= r <= top]
        env = dict(zip(self.ratios, self._envelope()))
        if want >= math.log(env[top]):
            new = top
        elif want <= math.log(env[foot]):
            new = foot
        else:
            k = next(i for i in range(1, len(rs)) if math.log(env[rs[i]]) >= want)
            a, b = rs[k - 1], rs[k]
            fa, fb = math.log(env[a]), math.log(env[b])
            new = math.exp(math.log(a) + (want - fa) / (fb - fa) * math.log(b / a)) if fb > fa else b
        if (change > 0 and new <= ratio * (1 + 1e-9)) or (change < 0 and new >= ratio * (1 - 1e-9)):
            return None
        return new


def _lnterp(xs, ys, x: float) -> float:
    """ys linear in ln x between the points, constant beyond the ends."""
    lx = [math.log(v) for v in xs]
    t = math.log(x)
    if t <= lx[0]:
        return ys[0]
    if t >= lx[-1]:
        return ys[-1]
    k = next(i for i in range(1, len(lx)) if lx[i] >= t)
    return ys[k - 1] + (t - lx[k - 1]) / (lx[k] - lx[k - 1]) * (ys[k] - ys[k - 1])


def ratio_relation(profile: str) -> RatioRelation | None:
    """The measured relation at ``profile`` (or its fallback); None without the file."""
    rows = _read(RATIO_CURVE)
    for p in FALLBACK.get(profile, (profile,)):
        got = sorted((r for r in rows if r["profile"] == p), key=lambda r: r["strength_ratio"])
        if len(got) >= 2:
            return RatioRelation(p, tuple(r["strength_ratio"] for r in got), tuple(r["fc_factor"] for r in got),
                                 tuple(r["sigma_t_factor"] for r in got))
    return None
