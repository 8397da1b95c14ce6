"""The calibration solver: bounded least squares on the log errors with a secant (Broyden) Jacobian.

Every simulated set is a ``Point``: its levers ``x`` (``levers.py``) and the simulated value of each
target.  The residual of a target is ln(sim/lab).  Each iteration:

  1. base = the best point so far (``rank``; a target not simulated at a point is predicted from the
     nearest point that has it, through the Jacobian; a set run on the first seed only carries the seed
     offsets measured on the sets run on every seed, ``seed_offsets``; ``scatter.py``);
  2. reach analysis: the bounded least-squares problem over the levers' ranges, as far as the runs support
     a linear model (``REACH`` lever steps beyond the values simulated so far: the model's responses
     saturate, e.g. fc in tau_cs/sigma_cn above ~2), says which targets can be met together (each within
     the tolerance plus twice the measured seed scatter, ``give_up_at``).  When some cannot, the
     lowest-priority one among those that miss is given up (weight ``W_GIVEN_UP``) and the analysis
     repeats; given up with every lever free once the scatter is measured, it stays given up.  With
     ``bond_range: auto`` a frozen bond range is freed only when sigma_t or fc is given up with it held at
     0 (``loop.make_solver`` starts it free when the lab's fc/sigma_t is beyond gamma 0's reach);
  3. step: the same problem inside the trust region (each lever's ``step`` x ``radius``), plus a small
     Tikhonov term so levers without effect stay put.  At gamma 0 with a measured relation of fc/sigma_t
     against the strength ratio (``loop.make_solver``), the SLT's order first: while the sets' fc/sigma_t
     misses the lab's, the step holds the ratio where the relation puts the lab's (``_ratio_move``) and
     solves the other levers around it; the peaks and mu move the ratio in the other steps.
     Priority order: while a kept target misses at the base, given-up targets have no weight; once all
     kept targets are met, the given-up ones pull with ``W_GIVEN_UP`` while the kept ones are aimed within
     ``SECONDARY_AIM`` of the tolerance (the secondary optimisation, which must not lose the kept targets
     to the seed scatter).

Before each step the Jacobian is refitted from every run so far (``update_jacobian``: a multi-secant,
least-change generalisation of Broyden's update, with the SLT seed as the prior, fitting only the levers
that move each target, ``levers.moves``); ``add`` adapts the trust
radius (halved after a failed or worse point, grown after a better one).  Given-up
targets rank only sets that meet every kept target (``rank``, for the base and the final set): they never
make another target's best set lose.

Pure (numpy and scipy); ``verify.py`` simulates the points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import lsq_linear

from . import scatter
from .final import final_set
from .levers import Lever, Target, clip_jacobian, moves

W_GIVEN_UP = 0.3     # weight of a given-up target once the kept ones are met: spare levers reduce its error
REG = 0.02           # Tikhonov weight on each lever move (lever units)
MIN_STEP = 0.01      # a step whose largest move is below this cannot change the result measurably
SAME_POINT = 0.005   # two points closer than this in every lever are the same simulation
COMPROMISE_ROUNDS = 6  # reweightings that look for a step meeting every kept target (see _compromise)
MIN_SECANT = 1e-3    # |dx| below which a secant pair is noise
REACH = 2.0          # the reach analysis trusts the linear model this many lever steps beyond the runs
PRIOR = 0.25         # weight of the SLT-seeded Jacobian against the runs' secants (lever units)
# The secondary optimisation (every kept target met, a given-up one pulls): its steps keep the kept targets
# predicted within SECONDARY_AIM of the tolerance, a margin for the seed scatter (smoke: several %)
SECONDARY_SCALE = 0.5
SECONDARY_AIM = 0.5
STEP_AIM = 0.7       # a step while a kept target misses: every kept one aimed within 70 % of the tolerance
# The reach analysis's linear model is fitted on scattered runs: a target is given up only when predicted
# to miss by more than the tolerance plus GIVE_UP_AT times the measured seed scatter (``give_up_at``), and
# for good only once that scatter is measured (what it buys: docs/decisions.md, benchmarks/loop_scatter.py).
GIVE_UP_AT = 2.0
PROBE_HOLD = 10.0    # a probe holds the targets before it this much harder than it pulls its own
STEP_FACTORS = (2.0, 0.5, 3.0, 0.25)  # propose_many's other trust radii, in the order they are added
RATIO_STEPS = 2      # steps that set the strength ratio from fc/sigma_t (one to set it, one to correct it)


@dataclass
class Point:
    name: str
    micro: dict
    x: np.ndarray
    values: dict                      # target name -> simulated value (mean over seeds), SI
    base: str | None = None           # the point it was proposed from
    failed: str | None = None         # why it could not be evaluated
    spread: dict = field(default_factory=dict)   # target name -> half the range over seeds
    seeds: tuple = ()
    per_seed: dict = field(default_factory=dict)  # seed -> {target name: value} (the seed offsets)

    def residual(self, t: Target) -> float | None:
        v = self.values.get(t.name)
        return None if v is None or not math.isfinite(v) or v <= 0 and t.kind != "nu" else t.residual(v)


@dataclass
class Analysis:
    given_up: dict                    # target name -> why
    predicted: dict                   # target name -> predicted ln error at the full-range optimum
    bond_range_freed: str | None = None


@dataclass
class Proposal:
    x: np.ndarray
    base: Point
    analysis: Analysis
    predicted: dict                   # target name -> predicted ln error after this step
    probe: str | None = None          # the given-up target this set tests (Solver._probe)
    radius_factor: float = 1.0        # its trust radius / the solver's (propose_many)


@dataclass
class Stop:
    reason: str
    analysis: Analysis | None = None


class Solver:
    def __init__(self, tgts: list[Target], active: list[Lever], J0: np.ndarray, tolerance: float,
                 frozen: set[str] | None = None, relation=None):
        self.targets, self.levers = tgts, active
        self.J0 = np.array(J0, dtype=float)  # the SLT-seeded prior
        self.J = self.J0.copy()
        self.tol = tolerance
        self.tol_r = math.log1p(tolerance)
        self.frozen = set(frozen or ())   # lever names held at their value (bond range before auto frees it)
        self.points: list[Point] = []
        self.radius = 1.0
        self.given_up: dict = {}
        self.traded: dict = {}            # kept targets the final set misses by priority (final.py)
        self.sticky: dict = {}            # given up with every lever free: given up for good (analyse)
        # A prediction never ends the search for a target: before it is given up for good, one set runs at
        # the lever values the linear model says are its best (its probe); target -> that set's name
        self.probes: dict = {}
        self._probing: str | None = None
        self.events: list[str] = []
        # fc/sigma_t against the strength ratio as measured at gamma 0 (reach.RatioRelation), or None: the
        # ratio is set from the lab's fc/sigma_t through it before the peaks and mu move it (_ratio_move)
        self.relation = relation
        self.ratio_steps = 0              # sets run from such a step
        self._ratio_pending: dict = {}    # base name -> why, for the step proposed from it
        self._pinned: dict = {}           # lever index -> its move, held while a step is solved

    # -- bookkeeping -----------------------------------------------------------------------------
    def point(self, name: str) -> Point | None:
        return next((p for p in self.points if p.name == name), None)

    def add(self, p: Point) -> None:
        base = self.point(p.base) if p.base else None
        self.points.append(p)
        why = self._ratio_pending.pop(p.base, None) if p.base else None
        if why is not None:
            self.ratio_steps += 1
            self.events.append(why)
        if self._probing is not None:
            self.probes[self._probing], self._probing = p.name, None
        if p.failed:
            self.radius *= 0.5
            return
        if base is None or base.failed:
            return
        worse = self.rank(p) > self.rank(base)
        self.radius = max(0.125, self.radius * 0.5) if worse else min(1.0, self.radius * 1.5)

    def update_jacobian(self, base: Point) -> None:
        """Multi-secant update: each row is the least-change fit to every point's difference from ``base``.

        Row i minimises PRIOR^2 |j - j0|^2 + sum_k w_k (dr_k - j . dx_k)^2 over the points k (dx_k, dr_k:
        their lever and residual differences from ``base``; w_k = 1/(1 + |dx_k|^2), nearer points count
        more).  With one point this is Broyden's rank-one update of the prior; with several it uses every
        run so far, which matters when each one costs minutes.  The prior j0 is the SLT-seeded Jacobian,
        so a lever the runs never moved keeps its SLT slope.  Only the entries of levers that move the
        target at all are fitted (``levers.moves``); clipped to plausible ranges.
        """
        J = self.J0.copy()
        others = [q for q in self.points if q is not base and not q.failed]
        off = self.seed_offsets()
        for i, t in enumerate(self.targets):
            rb = self.res(base, t, off)
            pairs = [(q.x - base.x, self.res(q, t, off) - rb) for q in others
                     if rb is not None and self.res(q, t, off) is not None]
            pairs = [(dx, dr) for dx, dr in pairs if float(dx @ dx) >= MIN_SECANT ** 2]
            cols = [j for j, lv in enumerate(self.levers) if moves(lv.name, t.kind)]
            if not pairs or not cols:
                continue
            A = PRIOR ** 2 * np.eye(len(cols))
            b = PRIOR ** 2 * self.J0[i, cols]
            for dx, dr in pairs:
                w = 1.0 / (1.0 + float(dx @ dx))
                A += w * np.outer(dx[cols], dx[cols])
                b += w * dr * dx[cols]
            J[i, cols] = np.linalg.solve(A, b)
        self.J = clip_jacobian(J, self.targets, self.levers)

    # -- residuals and merit -----------------------------------------------------------------------
    def seed_offsets(self) -> dict:
        """Per target, the mean ln(mean over the seeds / the first seed's value) (``scatter.offsets``)."""
        return scatter.offsets(self.points, self.targets)

    def seed_scatter(self) -> np.ndarray | None:
        """Per target, one seed's ln scatter about the mean over the seeds (``scatter.scatter``)."""
        return scatter.scatter(self.points, self.targets)

    def res(self, p: Point, t: Target, offsets: dict | None = None) -> float | None:
        """p's ln error of t as a mean over the seeds: a one-seed set carries the measured seed offset."""
        r = p.residual(t)
        if r is None or len(p.seeds) != 1:
            return r
        return r + (self.seed_offsets() if offsets is None else offsets).get(t.name, 0.0)

    def residuals(self, p: Point, predict: bool = True, offsets: dict | None = None) -> np.ndarray:
        """ln errors at ``p``; a target not simulated there is predicted from the nearest point that has it.
        ``offsets``: the seed offsets a one-seed set carries (default: those measured, ``seed_offsets``)."""
        out = np.full(len(self.targets), np.nan)
        off = self.seed_offsets() if offsets is None else offsets
        for i, t in enumerate(self.targets):
            r = self.res(p, t, off)
            if r is None and predict:
                have = [q for q in self.points if not q.failed and q.residual(t) is not None]
                if have:
                    q = min(have, key=lambda q: float(np.abs(q.x - p.x).max()))
                    r = self.res(q, t, off) + float(self.J[i] @ (p.x - q.x))
            out[i] = np.nan if r is None else r
        return out

    def weights(self, given_up: dict | None = None) -> np.ndarray:
        g = self.given_up if given_up is None else given_up
        return np.array([W_GIVEN_UP if t.name in g else 1.0 for t in self.targets])

    def rank(self, p: Point, offsets: dict | None = None, given_up: dict | None = None) -> tuple:
        """How good a set is, lexicographically: the kept targets' worst excess over the tolerance; then,
        among sets meeting every kept target, the given-up targets' errors; then the kept targets' sum of
        squares.  A given-up target only ranks sets that all meet every kept target, so it is never the
        reason another target's best set loses (as base of the next step or as the final set)."""
        if p.failed:
            return (math.inf, math.inf, math.inf)
        r = self.residuals(p, offsets=offsets)
        g = self.given_up if given_up is None else given_up
        kept = [i for i, t in enumerate(self.targets) if t.name not in g and not math.isnan(r[i])]
        given = [i for i, t in enumerate(self.targets) if t.name in g and not math.isnan(r[i])]
        excess = max((max(0.0, abs(math.expm1(r[i])) - self.tol) for i in kept), default=0.0)
        return (excess, sum(abs(r[i]) for i in given) if excess == 0 else 0.0,
                float(np.sum(r[kept] ** 2)) if kept else math.inf)

    def kept_met(self, p: Point) -> bool:
        """Every target not given up is simulated at p and within the tolerance (as a mean over seeds)."""
        r = self.residuals(p, predict=False)
        return not p.failed and all(not math.isnan(r[i]) and abs(math.expm1(r[i])) <= self.tol
                                    for i, t in enumerate(self.targets) if t.name not in self.given_up)

    def best(self) -> Point | None:
        """The base of the next step: the best complete point (every target simulated) when there is one;
        a target predicted for an incomplete point is a guess, never a reason to prefer it."""
        ok = [p for p in self.points if not p.failed]
        ok = [p for p in ok if self.complete(p)] or ok
        return min(ok, key=self.rank) if ok else None

    # -- the linear problems -------------------------------------------------------------------------
    def _solve(self, x0: np.ndarray, r: np.ndarray, w: np.ndarray, trust: bool, free: list[int],
               scale: float = 1.0) -> np.ndarray:
        dx = np.zeros(len(self.levers))
        rows = ~np.isnan(r)
        if not free or not rows.any():
            return dx
        lo, hi = [], []
        for j in free:
            a, b = self._bounds(j, x0, trust, scale)
            lo.append(a)
            hi.append(b)
        A = w[rows, None] * self.J[np.ix_(rows, free)]
        rhs = -w[rows] * r[rows]
        A = np.vstack([A, REG * np.eye(len(free))])
        rhs = np.concatenate([rhs, np.zeros(len(free))])
        sol = lsq_linear(A, rhs, bounds=(np.array(lo), np.array(hi)), method="bvls")
        dx[free] = sol.x
        return dx

    def _bounds(self, j: int, x0: np.ndarray, trust: bool, scale: float = 1.0) -> tuple[float, float]:
        """The move of lever j allowed from x0: the trust region, or the reach (``REACH`` lever steps beyond
        the values simulated so far), always within the lever's bounds."""
        lv = self.levers[j]
        if j in self._pinned:
            return self._pinned[j], self._pinned[j] + 1e-12
        a, b = lv.to_x(lv.lo) - x0[j], lv.to_x(lv.hi) - x0[j]
        if trust:
            s = lv.step * self.radius * scale
            a, b = max(a, -s), min(b, s)
        else:
            seen = [p.x[j] for p in self.points if not p.failed] or [x0[j]]
            a = max(a, min(seen) - REACH * lv.step - x0[j])
            b = min(b, max(seen) + REACH * lv.step - x0[j])
        return a, (b if b - a >= 1e-12 else a + 1e-12)

    def _free(self) -> list[int]:
        return [j for j, lv in enumerate(self.levers) if lv.name not in self.frozen]

    def analyse(self, base: Point) -> Analysis:
        """Which targets the levers can meet together (linearised at ``base``, whole lever ranges)."""
        r = self.residuals(base)
        freed = None
        given = self._give_up(base, r)
        if "bond_range" in self.frozen and any(k in given for k in ("sigma_t", "fc")):
            t_out = next(k for k in ("sigma_t", "fc") if k in given)
            freed = f"bond range freed: {t_out} is out of reach at gamma = 0 ({given[t_out]})"
            self.frozen.discard("bond_range")
            self.events.append(freed)
            given = self._give_up(base, r)
        # Given up with every lever free once the seed scatter is measured, a target stays given up: the
        # reach extrapolates beyond the runs, and winning it back costs an iteration (docs/decisions.md).
        for k, why in self.sticky.items():
            given.setdefault(k, why)
        given = {k: self._shown(k, why) for k, why in given.items()}
        if not self.frozen and self.seed_scatter() is not None:
            self.sticky.update({k: why for k, why in given.items() if self._probe_ran(k)})
        dx = self._solve(base.x, r, self.weights(given), False, self._free())
        pred = r + self.J @ dx
        return Analysis(given, {t.name: float(pred[i]) for i, t in enumerate(self.targets)
                                if not math.isnan(pred[i])}, freed)

    def _compromise(self, x0: np.ndarray, r: np.ndarray, w: np.ndarray, trust: bool, scale: float = 1.0,
                    aim: float = 0.9, miss_at: float | None = None):
        """Least squares aims every residual at 0; a target with full weight that it leaves beyond ``aim`` of
        the tolerance has its weight doubled and the problem is solved again (a few rounds), so the step aims
        at a compromise with all of them inside the tolerance when the linear model has one.
        Returns (dx, predicted, indices still beyond the tolerance, or beyond ``miss_at`` (ln) when given)."""
        w = w.copy()
        for _ in range(COMPROMISE_ROUNDS):
            dx = self._solve(x0, r, w, trust, self._free(), scale)
            pred = r + self.J @ dx
            miss = [i for i in range(len(self.targets))
                    if w[i] >= 1.0 and not math.isnan(pred[i]) and abs(pred[i]) > aim * self.tol_r]
            if not miss:
                break
            w[miss] *= 2.0
        lim = np.broadcast_to(self.tol_r if miss_at is None else miss_at, (len(self.targets),))
        miss = [i for i in range(len(self.targets))
                if w[i] >= 1.0 and not math.isnan(pred[i]) and abs(pred[i]) > lim[i]]
        return dx, pred, miss

    def _probe_ran(self, name: str) -> bool:
        p = self.point(self.probes.get(name, ""))
        return p is not None and not p.failed and p.values.get(name) is not None

    def _shown(self, name: str, why: str) -> str:
        """A given-up target's reason with the run that shows it (its probe), once it ran."""
        if not self._probe_ran(name) or "shown by" in why:
            return why
        p = self.point(self.probes[name])
        t = next(t for t in self.targets if t.name == name)
        return f"{why}; shown by {p.name}, run where the model put its best: {t.error(p.values[name]):+.0%}"

    def _probe(self, base: Point) -> Proposal | None:
        """The set that tests the first given-up target not yet tried: the levers where the linear model puts
        that target's best while it holds the targets before it (what its 'out of reach' rests on)."""
        r = self.residuals(base)
        kept: list[int] = []
        for i, t in enumerate(self.targets):
            if t.name not in self.given_up:
                kept.append(i)
                continue
            if t.name in self.probes:
                continue
            w = np.zeros(len(self.targets))
            w[kept], w[i] = PROBE_HOLD, 1.0
            dx = self._solve(base.x, r, w, False, self._free())
            pred = r + self.J @ dx
            x = base.x + dx
            near = next((p for p in self.points if np.abs(p.x - x).max() < min(SAME_POINT, self.tol_r / 8)), None)
            if near is not None:  # that set already ran: it is the probe
                self.probes[t.name] = near.name
                continue
            self._probing = t.name
            self.events.append(f"{t.name} predicted out of reach ({self.given_up[t.name]}): a set runs where "
                               "the model puts its best before it is given up")
            an = Analysis(dict(self.given_up), {})
            return Proposal(x, base, an, {tt.name: float(pred[k]) for k, tt in enumerate(self.targets)
                                          if not math.isnan(pred[k])}, probe=t.name)
        return None

    def give_up_at(self):
        """The ln miss beyond which a target counts as out of reach: the tolerance plus GIVE_UP_AT times the
        seed scatter measured so far (none before a set ran on every seed)."""
        sc = self.seed_scatter()
        return self.tol_r if sc is None else self.tol_r + GIVE_UP_AT * sc

    def _give_up(self, base: Point, r: np.ndarray) -> dict:
        """Lexicographic reach: in priority order, a target is kept when it and every target kept before it
        can be met together (a compromise within the reach, each within ``give_up_at``: the margin for a
        linear model fitted on scattered runs); otherwise it is given up."""
        given: dict = {}
        kept: list[int] = []
        for i, t in enumerate(self.targets):
            if math.isnan(r[i]):  # not simulated anywhere yet: nothing to judge
                kept.append(i)
                continue
            w = np.zeros(len(self.targets))
            w[kept + [i]] = 1.0
            _, pred, miss = self._compromise(base.x, r, w, False, miss_at=self.give_up_at())
            if not miss:
                kept.append(i)
                continue
            names = [self.targets[k].name for k in kept]
            given[t.name] = (f"predicted {math.expm1(pred[i]):+.0%} at best within the levers' reach while "
                             f"{', '.join(names) or 'nothing else'} {'is' if len(names) == 1 else 'are'} met")
        return given

    # -- one iteration ---------------------------------------------------------------------------------
    def propose(self) -> Proposal | Stop:
        base = self.best()
        if base is None:
            return Stop("no set could be evaluated")
        r = self.residuals(base, predict=False)
        if not np.isnan(r).any() and np.all(np.abs(np.expm1(r)) <= self.tol):
            return Stop("converged: every target within the tolerance")
        for _ in range(2):  # what is given up changes the merit, so possibly the base: settle both
            self.update_jacobian(base)
            an = self.analyse(base)
            self.given_up = an.given_up
            again = self.best()
            if again is base:
                break
            base = again
        # a probe spends an iteration: only once the kept targets are met (the search for them comes first)
        probe = self._probe(base) if self.given_up and self.kept_met(base) else None
        if probe is not None:
            return probe
        # Priority order: while a kept target misses at the base, given-up targets do not pull at all;
        # once every kept target is met they pull with W_GIVEN_UP, in half steps, unless that loses a kept one.
        kept_met = self.kept_met(base)
        w = self.weights()
        if not kept_met:
            w[[i for i, t in enumerate(self.targets) if t.name in self.given_up]] = 0.0
        secondary = kept_met and bool(self.given_up)
        r = self.residuals(base)
        self._ratio_pending.pop(base.name, None)
        pin = self._ratio_move(base)
        J = self.J
        if pin is not None:  # the SLT's order: the ratio from fc and sigma_t, the other levers around it
            j, d, chord, why = pin
            self._pinned, self.J = {j: d}, J.copy()
            for i, t in enumerate(self.targets):
                if t.kind in chord:
                    self.J[i, j] = chord[t.kind]
            self._ratio_pending[base.name] = why
        try:
            dx, _, miss = self._compromise(base.x, r, w, True, SECONDARY_SCALE if secondary else 1.0,
                                           SECONDARY_AIM if secondary else STEP_AIM)
            if secondary and miss:  # the pull of a given-up target would lose a kept one: kept targets only
                w[[i for i, t in enumerate(self.targets) if t.name in self.given_up]] = 0.0
                dx, _, _ = self._compromise(base.x, r, w, True, SECONDARY_SCALE, STEP_AIM)
        finally:
            self._pinned, self.J = {}, J
        if np.abs(dx).max() < min(MIN_STEP, self.tol_r / 4):
            kept = [t.name for t in self.targets if t.name not in self.given_up]
            return Stop(f"no lever move is predicted to improve the targets further (base {base.name}; "
                        f"kept: {', '.join(kept)})", an)
        x = base.x + dx
        for p in self.points:
            if np.abs(p.x - x).max() < min(SAME_POINT, self.tol_r / 8):
                return Stop(f"the step leads back to {p.name}: nothing left to gain", an)
        pred = self.residuals(base) + self.J @ dx
        return Proposal(x, base, an, {t.name: float(pred[i]) for i, t in enumerate(self.targets)
                                      if not math.isnan(pred[i])})

    def _ratio_move(self, base: Point):
        """(lever index, move, the relation's chord of fc and sigma_t, why) when the model's fc/sigma_t at the
        base's strength ratio (``_ratio_miss``) misses the lab's by more than the tolerance and the measured
        relation (``self.relation``) puts the lab's at another ratio; else None.  At most RATIO_STEPS per
        calibration, at gamma 0 only, and not for a sigma_t or fc given up for good (on a run)."""
        names = [lv.name for lv in self.levers]
        kinds = [t.kind for t in self.targets]
        if (self.relation is None or self.ratio_steps >= RATIO_STEPS or "strength_ratio" not in names
                or "strength_ratio" in self.frozen or not {"fc", "sigma_t"} <= set(kinds)
                or ("bond_range" in names and "bond_range" not in self.frozen)
                or base.micro.get("bond_range", 0.0) > 0 or {"fc", "sigma_t"} & set(self.sticky)):
            return None
        j = names.index("strength_ratio")
        lv = self.levers[j]
        ratio = lv.from_x(base.x[j])
        miss = self._ratio_miss(ratio, kinds.index("fc"), kinds.index("sigma_t"), j)
        if miss is None or abs(miss) <= self.tol_r:
            return None
        new = self.relation.ratio_for(ratio, -miss, lv.lo)
        if new is None:
            return None
        new = min(max(new, lv.lo), lv.hi)
        d = lv.to_x(new) - base.x[j]
        if abs(d) < MIN_STEP:
            return None
        why = (f"strength ratio {ratio:.3g} -> {new:.3g}: the lab's fc/sigma_t is {math.expm1(-miss):+.0%} from "
               f"the model's at {ratio:.3g} (its sets so far, through the relation measured at "
               f"{self.relation.profile}); set before the peaks and mu move the ratio")
        return j, d, self.relation.chord(ratio, new), why

    def _ratio_miss(self, ratio: float, i_fc: int, i_st: int, j: int) -> float | None:
        """ln of the model's fc/sigma_t at ``ratio`` over the lab's: every set run so far, each brought to
        ``ratio`` through the relation (one set's fc/sigma_t scatters by the seed as much as the relation
        rises), weighted by its seeds; None before two sets have both."""
        off = self.seed_offsets()
        got = []
        for p in self.points:
            if p.failed:
                continue
            a, b = self.res(p, self.targets[i_fc], off), self.res(p, self.targets[i_st], off)
            if a is None or b is None:
                continue
            q = self.levers[j].from_x(p.x[j])
            got.append((a - b - math.log(self.relation.factor(q)), max(1, len(p.seeds))))
        if len(got) < 2:
            return None
        return sum(m * w for m, w in got) / sum(w for _, w in got) + math.log(self.relation.factor(ratio))

    def ratio_reach(self, num: str, den: str, p: Point) -> tuple[float, float] | None:
        """The range of num/den (e.g. fc/sigma_t) the linearised model reaches from ``p`` within the free
        levers' reach (as the analysis uses it); None when ``p`` lacks either."""
        names = [t.name for t in self.targets]
        if num not in names or den not in names or not (p.values.get(num) and p.values.get(den)):
            return None
        i, k = names.index(num), names.index(den)
        d = self.J[i] - self.J[k]
        lo = hi = math.log(p.values[num] / p.values[den])
        for j in self._free():
            a, b = self._bounds(j, p.x, False)
            a, b = d[j] * a, d[j] * b
            lo, hi = lo + min(a, b), hi + max(a, b)
        return math.exp(lo), math.exp(hi)

    # -- the answer --------------------------------------------------------------------------------------
    def complete(self, p: Point) -> bool:
        return not p.failed and all(p.residual(t) is not None for t in self.targets)

    def final(self, seeds: int = 1, by_priority: bool = False) -> Point | None:
        """The best set (``final.final_set``); ``by_priority``: the set to report (and ``traded``)."""
        p, traded = final_set(self, seeds, by_priority)
        if by_priority:
            self.traded = traded
        return p

    # -- several sets per iteration (spare workers) ------------------------------------------------------
    def propose_many(self, k: int) -> list[Proposal] | Stop:
        """Up to ``k`` proposals from the same base: ``propose()``'s step, then the steps of trust radii
        ``STEP_FACTORS`` times larger or smaller (the line search a sequential loop does over several
        iterations, run at once on spare workers).  A probe or ``k`` 1 gives ``propose()``'s alone."""
        first = self.propose()
        if isinstance(first, Stop):
            return first
        out = [first]
        if k <= 1 or first.probe is not None:
            return out
        r0 = self.radius
        try:
            for f in STEP_FACTORS:
                if len(out) >= k:
                    break
                self.radius = r0 * f
                p = self.propose()
                if (isinstance(p, Proposal) and p.probe is None
                        and all(np.abs(p.x - q.x).max() >= min(SAME_POINT, self.tol_r / 8) for q in out)):
                    p.radius_factor = f
                    out.append(p)
        finally:
            self.radius = r0
        return out

    def add_many(self, points: list[Point], factors: list[float]) -> None:
        """Add the sets of one iteration (``propose_many``'s, ``factors`` their radius factors); the trust
        radius follows the best of them: grown from its radius when it beats the base, else halved."""
        r0 = self.radius
        for p in points:
            self.add(p)
        base = self.point(points[0].base) if points[0].base else None
        ok = [(self.rank(p), f) for p, f in zip(points, factors) if not p.failed]
        if base is None or base.failed or not ok:
            self.radius = max(0.125, r0 * 0.5) if not ok else self.radius
            return
        best, f = min(ok, key=lambda x: x[0])
        self.radius = min(1.0, r0 * f * 1.5) if best < self.rank(base) else max(0.125, r0 * 0.5)
