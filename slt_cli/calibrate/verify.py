"""Calibration by simulation: the analytic candidates, then the solver's iterations, on YADE.

Stages (each one batch of runs on the executor, so the two workers stay busy):
  1. candidates: every analytic set (set1, set2, brazilian) as a Brazilian and a UCS test;
  2. iterations (``solver.py``, driven by ``loop.py``): one set per iteration, moving every lever together
     (bounded least squares on the log errors, Broyden Jacobian seeded from the SLT relations), each run as
     Brazilian, UCS and a biaxial test per lab confining stress;
  3. seed replicates: the final set on ``options.seeds`` packing seeds; the tolerance is judged on the mean.

Every run goes through ``runner.run_one`` (via ``engine.executor.execute``), so a rerun finds every finished
run by its key and recomputes nothing; the loop is deterministic given the results, so it retraces the same
sets.  A failed run makes its set a failed point (the solver shrinks its step), never a crashed command: the
caller writes the report and then raises one RunError line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..engine.parse import macro_properties
from ..engine.scenes import SCENES
from ..errors import InputError, SetupError, TableError
from ..inputs import CalibrationInput
from ..paths import DEFAULT_OUT
from . import levers as L
from .analytic import AnalyticResult, simulation_start, start_gamma
from .loop import make_solver, run_loop
from .solver import Point

CALIBRATED = ("rmin", "ratio", "sigma_cn", "tau_cs", "kk", "E_c", "mu")


@dataclass
class Settings:
    profile: str = "fast"
    seed: int = 1
    seeds: int = 2
    tolerance: float = 0.10
    max_iter: int = 8
    max_runs: int = 30
    kk_free: bool = True
    bond_range: float | str = "auto"
    workers: int = 2
    out: Path = DEFAULT_OUT
    timeout: float | None = None
    template_root: str | None = None
    approach: str | None = "none"  # the profile to iterate at before the target one: auto, none, a profile
    approach_runs: int = 40  # run budget at that cheaper profile (approach.py)
    kinds: object = SCENES  # the registry the runner asks for a spec's packing, template and context
    executor: object = None  # engine.executor.ExecutorChoice (--executor); None: the local pool

    def as_dict(self) -> dict:
        return {"profile": self.profile, "seed": self.seed, "seeds": self.seed_list(), "tolerance": self.tolerance,
                "max_iter": self.max_iter, "max_runs": self.max_runs, "adjust_kk": self.kk_free,
                "bond_range": self.bond_range, "workers": self.workers, "out": str(self.out),
                "timeout": self.timeout, "approach": self.approach_profile(), "approach_runs": self.approach_runs}

    def approach_profile(self) -> str | None:
        from .approach import approach_profile
        return approach_profile(self.approach, self.profile)

    def seed_list(self) -> tuple:
        return tuple(self.seed + i for i in range(self.seeds))


@dataclass
class Trial:
    """One micro-parameter set, its runs and what they gave (per seed and the mean)."""

    name: str
    micro: dict
    origin: str
    runs: dict = field(default_factory=dict)       # "<test> seed <n>" -> run record
    by_seed: dict = field(default_factory=dict)    # seed -> {target name: value}

    def as_dict(self) -> dict:
        return {"name": self.name, "origin": self.origin, "micro": self.micro,
                "by_seed": {str(k): v for k, v in self.by_seed.items()}, "runs": self.runs}


def lab_values(inp: CalibrationInput) -> dict:
    lab = inp.lab
    out = {"sigma_t": lab.brazilian_tensile_strength, "fc": lab.ucs, "E": lab.youngs_modulus,
           "nu": lab.poisson_ratio,
           "triaxial": [{"confining": t.confining, "peak": t.peak} for t in lab.triaxial]}
    if lab.cohesion is not None:
        out["c"] = lab.cohesion
    if lab.friction_angle is not None:
        out["phi"] = math.radians(lab.friction_angle)
    return out


def coefficients(start: AnalyticResult, tables) -> dict:
    """The table coefficients at the start's geometry that seed the Jacobian (eqs. 12, 13, 16, 19, 26)."""
    out: dict = {"h_U": start.h_u}
    for step in ("E_c", "set1", "set2"):
        for k, v in start.provenance.get(step, {}).get("coefficients", {}).items():
            out[k] = v["value"]
    for k in ("b_s", "c_s", "d_s"):
        try:
            out[k] = tables.lookup(k, start.rmin, start.ratio).value
        except TableError:
            pass  # levers.n_phi has the paper's fallbacks
    return out


class Verification:
    """The loop for one input; ``run()`` returns the report object (SI, JSON-able)."""

    def __init__(self, inp: CalibrationInput, start: AnalyticResult, settings: Settings,
                 executor=None, yade=None, progress=None, tables=None, on_run=None):
        self.inp, self.start, self.s = inp, start, settings
        self.on_run = on_run  # called with each finished run's executor Outcome (the progress bar)
        self.lab = lab_values(inp)
        self.names = inp.target_names()
        self._executor, self._yade, self._checked = executor, yade, False
        self._tables = tables
        self.progress = progress or (lambda msg: None)
        self.trials: dict[str, Trial] = {}
        self.records: dict[str, dict] = {}      # run key -> first record (distinct runs)
        self.failures: list[dict] = []
        self._failed: set = set()
        self.solver = None

    # -- specs and runs ----------------------------------------------------------------------
    def spec(self, micro: dict, kind: str, seed: int, confining: float = 0.0, profile: str | None = None) -> dict:
        from ..engine import scenes
        loading = {"confining": confining} if kind == "biaxial" else {}
        m = {k: micro[k] for k in CALIBRATED}
        if micro.get("bond_range"):
            m["bond_range"] = micro["bond_range"]
        return scenes.test_spec(kind, m, loading, profile=profile or self.s.profile, seed=seed)

    def tests(self, full: bool) -> list[tuple[str, str, float]]:
        """(label, kind, confining) of one set's runs on one seed."""
        out = []
        if "sigma_t" in self.names:
            out.append(("brazilian", "brazilian", 0.0))
        if {"fc", "E", "nu"} & set(self.names) or not out:
            out.append(("ucs", "ucs", 0.0))
        if full and {"triaxial", "c", "phi"} & set(self.names):
            out += [(L.triaxial_name(t["confining"]).replace("triaxial", "biaxial"), "biaxial", t["confining"])
                    for t in self.lab["triaxial"]]
        return out

    def cost(self, full: bool, n_seeds: int) -> int:
        return n_seeds * len(self.tests(full))

    def slots(self) -> int:
        """Sets an iteration can run at once on one seed: the workers over one set's runs (at least 1; the
        default 2 workers and a set of 4 runs give 1, the sequential loop)."""
        return max(1, int(self.s.workers) // max(1, len(self.tests(True))))

    def check_budget(self, n_candidates: int) -> None:
        """The runs the loop makes whatever the budget (run_loop): the candidates, the best one's biaxial
        tests and its other seeds.  A smaller budget could not be kept: refused before any run."""
        parts = [(n_candidates * self.cost(False, 1), f"the {n_candidates} candidate sets"),
                 (self.cost(True, 1) - self.cost(False, 1), "the best set's biaxial tests"),
                 (self.cost(True, self.s.seeds - 1), "its other seeds")]
        if not n_candidates:  # an approach at a cheaper profile: the target profile runs its final set only
            parts = [(self.cost(True, 1), f"the approach's final set at {self.s.profile}"), parts[2]]
        need = sum(n for n, _ in parts)
        if self.s.max_runs < need:
            detail = ", ".join(f"{what} {n}" for n, what in parts if n)
            raise InputError(f"run budget (--max-runs or options.max_runs) {self.s.max_runs} is below the {need} runs "
                             f"every calibration makes ({detail}): give at least {need}")

    def _ensure_yade(self, items) -> None:
        """Check YADE only when something has to run: a rerun over finished runs needs no YADE."""
        from ..engine import runner
        from ..engine.profile import YadeProfile
        if self._checked:
            return
        if not [spec for _, spec in items
                if not runner.is_done(spec, self.s.out, self.s.template_root, self.s.kinds)]:
            return
        from ..engine.executor import check_yade
        if self._yade is None:
            self._yade = YadeProfile.load()
        check_yade(self._yade, self._executor_())  # on a worker, when the cluster is not ours
        self._checked = True

    def _planned(self, spec: dict):
        """The run planned once, then handed on; a spec that cannot be planned stays a spec (the
        executor records why as that run's failure)."""
        from ..engine import runner
        try:
            return runner.plan_run(spec, self.s.template_root, self.s.kinds)
        except SetupError:
            return spec

    def _executor_(self):
        if self._executor is None:
            from ..engine.executor import make_executor
            self._executor = make_executor(self.s.workers, self.s.executor)
        return self._executor

    def evaluate(self, name: str, micro: dict, *, base, seeds, full) -> Point:
        """Simulate one set on ``seeds`` (finished runs are reused) and return its solver point."""
        return self.evaluate_many([(name, micro, base)], seeds=seeds, full=full)[0]

    def evaluate_many(self, sets: list, *, seeds, full, profile: str | None = None) -> list[Point]:
        """Simulate several sets ``(name, micro, base)`` on ``seeds`` in one batch of runs (the workers take
        them all at once; at ``profile``, default the settings') and return their solver points."""
        from ..engine.profile import YadeProfile
        from ..engine.executor import execute
        wanted = {name: [(f"{label} seed {seed}", kind, seed, self.spec(micro, kind, seed, conf, profile))
                         for seed in seeds for label, kind, conf in self.tests(full)] for name, micro, _ in sets}
        items = [(f"{name}/{lab}", self._planned(spec)) for name, _, _ in sets for lab, _, _, spec in wanted[name]]
        self._ensure_yade(items)
        outcomes = execute(items, self.s.out, self._executor_(), profile=self._yade or YadeProfile.load(),
                           timeout=self.s.timeout, template_root=self.s.template_root, kinds=self.s.kinds,
                           on_result=self.on_run)
        by_plan = {o.plan: o.result for o in outcomes}
        return [self._point(name, micro, base, seeds, full, wanted[name], by_plan) for name, micro, base in sets]

    def _point(self, name, micro, base, seeds, full, wanted, by_plan) -> Point:
        t = self.trials.setdefault(name, Trial(name, micro, "analytic start" if base is None else f"step from {base}"))
        failed = None
        for label, kind, seed, spec in wanted:
            rec = self._record(by_plan.get(f"{name}/{label}"), spec)
            t.runs[label] = rec
            vals = t.by_seed.setdefault(seed, {})
            if rec["status"] != "ok":
                failed = failed or f"{label}: {rec['status']}: {rec['reason']}"
                if (name, label) not in self._failed:
                    self._failed.add((name, label))
                    self.failures.append({"set": name, "test": label, **{k: rec[k] for k in (
                        "status", "reason", "key", "log")}})
                continue
            vals.update(L.run_values(kind, spec["loading"].get("confining", 0.0), rec["macro"]))
        if full and {"c", "phi"} & set(self.names):
            for seed in seeds:  # Mohr-Coulomb c and phi of the biaxial peaks (eq. 23)
                L.add_mohr_coulomb(t.by_seed.get(seed, {}), self.lab["triaxial"])
        values, spread = {}, {}
        for tg in self.solver.targets:
            got = [t.by_seed[s][tg.name] for s in seeds if tg.name in t.by_seed.get(s, {})]
            if len(got) == len(seeds):
                values[tg.name] = float(np.mean(got))
                spread[tg.name] = float((max(got) - min(got)) / 2)
        if not failed and not all(n in values for n in ("fc", "sigma_t", "E") if n in self.names):
            failed = "a run finished without the properties it should give"
        per_seed = {s: {tg.name: t.by_seed[s][tg.name] for tg in self.solver.targets
                        if tg.name in t.by_seed.get(s, {})} for s in seeds}
        return Point(name, micro, L.to_x(micro, self.solver.levers), values, base=base, failed=failed,
                     spread=spread, seeds=tuple(seeds), per_seed=per_seed)

    def _record(self, res, spec) -> dict:
        if res is None:  # interrupted before it ran
            return {"kind": spec["kind"], "status": "crashed", "reason": "not run (interrupted)",
                    "key": None, "path": None, "log": None, "cached": False, "wall_time": 0.0, "macro": {}}
        unplanned = res.key == "?"  # the executor's stand-in for a run that could not even be set up
        if not unplanned and res.key in self.records:
            return self.records[res.key]
        rec = {"kind": res.kind, "status": res.status, "reason": res.reason, "key": None if unplanned else res.key,
               "path": None if unplanned else str(res.path), "log": None if unplanned else str(res.log),
               "cached": bool(res.cached), "seed": spec["seed"], "profile": spec.get("profile"),
               "wall_time": float(res.wall_time), "macro": {},
               "size": [spec["scene"]["width"], spec["scene"]["height"]]}
        if res.status == "ok":
            macro = _parse(res.path)
            if macro.get("status", "ok") != "ok":
                rec["status"], rec["reason"] = "failed", f"parse: {macro.get('reason', '?')}"
            else:
                rec["macro"] = {k: v for k, v in macro.items()
                                if isinstance(v, (int, float)) and not isinstance(v, bool)}
                rec["yade_version"] = _yade_version(res.path)
        if not unplanned:
            self.records[res.key] = rec
        return rec

    # -- the stages --------------------------------------------------------------------------
    def candidates(self, profile: str | None = None, bias=None) -> list[tuple[str, dict]]:
        """The analytic sets; at a bond range gamma > 0 (fixed, or where auto starts) their strengths and E_c
        are divided by the factors the measured map gives at gamma (reach.factors), since the tables hold
        gamma = 0 only.  ``profile``, ``bias`` (approach.Bias): the sets a cheaper profile starts from, their
        strengths and E_c divided by its bias to the target profile (it aims at lab / bias)."""
        profile = profile or self.s.profile
        return simulation_start(self.start, self.gamma_start(profile), profile, bias)

    def gamma_start(self, profile: str | None = None) -> float:
        """The bond range the candidates are run at: the given one, or where auto starts (the measured map)."""
        return start_gamma(self.s.bond_range, self.lab, profile or self.s.profile)

    def run(self) -> dict:
        from ..lookup import load as load_tables
        s = self.s
        cands = self.candidates()
        cheap = s.approach_profile()
        self.check_budget(0 if cheap else len(cands))
        tables = self._tables or load_tables(self.start.tables)
        self.solver = make_solver(self.lab, self.names, cands[0][1], coefficients(self.start, tables),
                                  s.tolerance, bond_range=s.bond_range, kk_free=s.kk_free, tables=tables,
                                  gamma_hi=L.gamma_max(s.profile), profile=s.profile)
        if cheap:
            return self._run_approach(cheap, tables)
        self.progress(f"simulating {len(cands)} candidate sets ({', '.join(lab for lab, _, _ in self.tests(False))}, "
                      f"profile {s.profile}); budget {s.max_runs} runs")
        res = run_loop(self.solver, self.evaluate, cands, seeds=s.seed_list(), max_iter=s.max_iter,
                       budget=s.max_runs, cost=self.cost, progress=self.progress, parallel=self.slots(),
                       evaluate_many=self.evaluate_many)
        from .summary import report_object
        return report_object(self, res)

    def _run_approach(self, cheap: str, tables) -> dict:
        """approach.py: the loop at ``cheap`` aiming at lab / bias, the check and the final set at the
        target profile."""
        from . import approach as A
        from .summary import report_object
        s = self.s
        bias = A.start_bias(self.solver.targets, A.prior_bias(cheap, s.profile), cheap, s.profile,
                            self.gamma_start(cheap))
        prefix = f"{cheap}:"
        cands = [(prefix + n, m) for n, m in self.candidates(cheap, bias)]
        lab_cheap = {**self.lab, **{k: self.lab[k] / bias.factor(k) for k in ("sigma_t", "fc", "E", "nu")
                                    if k in self.lab}}
        self.cheap_solver = make_solver(lab_cheap, self.names, cands[0][1], coefficients(self.start, tables),
                                        s.tolerance, bond_range=s.bond_range, kk_free=s.kk_free, tables=tables,
                                        gamma_hi=L.gamma_max(cheap), profile=cheap)
        self.progress(f"approaching at profile {cheap} ({len(cands)} candidate sets, budget {s.approach_runs} runs "
                      f"there), then checking at {s.profile} (budget {s.max_runs} runs)")

        def cheap_many(sets, *, seeds, full):
            return self.evaluate_many(sets, seeds=seeds, full=full, profile=cheap)

        res, info = A.run_approach(self.cheap_solver, self.solver, bias, cands, cheap_many=cheap_many,
                                   fine_many=self.evaluate_many, seeds=s.seed_list(), max_iter=s.max_iter,
                                   budget=s.max_runs, cheap_budget=s.approach_runs, cost_cheap=self.cost,
                                   cost_fine=self.cost, progress=self.progress, parallel_cheap=self.slots(),
                                   parallel_fine=self.slots(), prefix=prefix)
        doc = report_object(self, res)
        doc["approach"] = {"profile": cheap, "target": s.profile, "bias": bias.as_dict(),
                           "runs": info["cheap_runs"], "rounds": info["rounds"], "log": info["log"],
                           "trials": [t for t in _cheap_trials(self) ]}
        return doc

    def close(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True)


def _cheap_trials(v) -> list[dict]:
    from .summary import trials_of
    return trials_of(v, v.cheap_solver)


def _yade_version(path) -> str | None:
    try:
        import h5py
        with h5py.File(path, "r") as f:
            v = f.attrs.get("yade_version")
    except OSError:
        return None
    return v.decode() if isinstance(v, bytes) else (None if v is None else str(v))


def _parse(path) -> dict:
    try:
        return dict(macro_properties(path))
    except Exception as err:  # noqa: BLE001 - one unreadable result is that run's failure
        return {"status": "failed", "reason": f"{type(err).__name__}: {err}"}


def verify(inp: CalibrationInput, start: AnalyticResult, settings: Settings | None = None, **kw) -> dict:
    """The calibration by simulation from the analytic ``start``: returns the report object (SI)."""
    v = Verification(inp, start, settings or Settings(), **kw)
    try:
        return v.run()
    finally:
        v.close()
