"""Simulate-and-adjust: the analytic candidate sets checked by simulation, then adjusted by rule.

Stages (each one batch of runs on the executor, so the two workers stay busy):
  1. candidates: every analytic set (set1, set2, brazilian) as a Brazilian and a UCS test;
  2. adjust (``adjust.py``): keep the strength ratio whose fc/sigma_t matches the lab's, scale sigma_cn by
     sigma_t and E_c by E, simulate the new set; repeat until sigma_t, fc and E are within the tolerance,
     ``max_iter`` adjusted sets were simulated, or a proposal repeats a set (nothing left to gain);
  3. triaxial: the final set as biaxial tests at the lab's confining stresses.

Every run goes through ``runner.run_one`` (via ``engine.executor.execute``), so a rerun finds every
finished run by its key and recomputes nothing; the loop is deterministic given the results, so it
retraces the same sets.  A failed run is recorded with its reason and stops what depends on it, never
the command: the caller writes the report and then raises one RunError line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from ..engine.kinds import KINDS
from ..errors import SetupError
from ..engine.parse import macro_properties
from ..paths import DEFAULT_OUT
from ..inputs import CalibrationInput
from . import adjust
from .analytic import AnalyticResult

CALIBRATED = ("rmin", "ratio", "sigma_cn", "tau_cs", "kk", "E_c", "mu")


@dataclass
class Settings:
    profile: str = "fast"
    seed: int = 1
    tolerance: float = 0.10
    max_iter: int = 3
    adjust_kk: bool = False
    target: str = "sigma_t"
    workers: int = 2
    out: Path = DEFAULT_OUT
    timeout: float | None = None
    template_root: str | None = None
    kinds: object = KINDS  # the registry the runner asks for a spec's packing, template and context

    def as_dict(self) -> dict:
        return {"profile": self.profile, "seed": self.seed, "tolerance": self.tolerance,
                "max_iter": self.max_iter, "adjust_kk": self.adjust_kk, "strength_target": self.target,
                "workers": self.workers,
                "out": str(self.out), "timeout": self.timeout}


@dataclass
class Trial:
    """One micro-parameter set and what its simulations gave."""

    name: str
    micro: dict                      # CALIBRATED keys, SI
    origin: str                      # how the set was obtained
    stage: str                       # candidates | adjust <n>
    derivation: dict = field(default_factory=dict)
    runs: dict = field(default_factory=dict)       # label (brazilian, ucs, biaxial@1MPa) -> run record
    simulated: dict = field(default_factory=dict)  # sigma_t, fc, E, nu (SI)
    triaxial: list = field(default_factory=list)   # [{confining, peak_lab, sigma1_peak, error}]

    def errors(self, lab: dict) -> dict:
        return adjust.rel_errors(self.simulated, lab)

    def view(self) -> dict:
        return {"name": self.name, "micro": self.micro, "simulated": self.simulated}

    def as_dict(self, lab: dict) -> dict:
        return {"name": self.name, "stage": self.stage, "origin": self.origin, "micro": self.micro,
                "derivation": self.derivation, "simulated": self.simulated, "errors": self.errors(lab),
                "triaxial": self.triaxial, "runs": self.runs}


def lab_values(inp: CalibrationInput) -> dict:
    lab = inp.lab
    return {"sigma_t": lab.brazilian_tensile_strength, "fc": lab.ucs, "E": lab.youngs_modulus,
            "nu": lab.poisson_ratio,
            "triaxial": [{"confining": t.confining, "peak": t.peak} for t in lab.triaxial]}


def _mpa(x: float) -> str:
    return f"{x / 1e6:g}MPa"


class Verification:
    """The loop for one input; ``run()`` returns the report object (SI, JSON-able)."""

    def __init__(self, inp: CalibrationInput, start: AnalyticResult, settings: Settings,
                 executor=None, yade=None, progress=None):
        self.inp, self.start, self.s = inp, start, settings
        self.lab = lab_values(inp)
        self._executor, self._yade, self._checked = executor, yade, False
        self.progress = progress or (lambda msg: None)
        self.trials: list[Trial] = []
        self.steps: list[dict] = []
        self.failures: list[dict] = []
        self.runs_launched = 0
        self.runs_cached = 0

    # -- specs and runs ----------------------------------------------------------------------
    def spec(self, micro: dict, kind: str, confining: float = 0.0) -> dict:
        from ..engine import scenes
        loading = {"confining": confining} if kind == "biaxial" else {}
        return scenes.test_spec(kind, {k: micro[k] for k in CALIBRATED}, loading,
                                profile=self.s.profile, seed=self.s.seed)

    def _ensure_yade(self, items) -> None:
        """Check YADE only when something has to run: a rerun over finished runs needs no YADE."""
        from ..engine import runner
        from ..engine.profile import YadeProfile
        if self._checked:
            return
        todo = [spec for _, spec in items if not runner.is_done(spec, self.s.out, self.s.template_root, self.s.kinds)]
        if not todo:
            return
        if self._yade is None:
            self._yade = YadeProfile.load()
        self._yade.check()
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
            from ..engine.executor import LocalExecutor
            self._executor = LocalExecutor(self.s.workers)
        return self._executor

    def simulate(self, wanted: list[tuple[Trial, str, dict]]) -> None:
        """Run (trial, label, spec) items as one batch and fill each trial's runs and results."""
        from ..engine.profile import YadeProfile
        from ..engine.executor import execute
        items = [(f"{t.name}/{label}", self._planned(spec)) for t, label, spec in wanted]
        self._ensure_yade(items)
        outcomes = execute(items, self.s.out, self._executor_(), profile=self._yade or YadeProfile.load(),
                           timeout=self.s.timeout, template_root=self.s.template_root, kinds=self.s.kinds)
        by_plan = {o.plan: o.result for o in outcomes}
        for t, label, spec in wanted:
            res = by_plan.get(f"{t.name}/{label}")
            rec = self._record(res, spec)
            t.runs[label] = rec
            if rec["status"] != "ok":
                self.failures.append({"set": t.name, "test": label, **{k: rec[k] for k in (
                    "status", "reason", "key", "log")}})
                continue
            macro = rec["macro"]
            if label.startswith("biaxial"):
                continue
            for q in KINDS[spec["kind"]].takes:
                if macro.get(q) is not None and math.isfinite(macro[q]):
                    t.simulated[q] = float(macro[q])

    def _record(self, res, spec) -> dict:
        if res is None:  # interrupted before it ran
            return {"kind": spec["kind"], "status": "crashed", "reason": "not run (interrupted)",
                    "key": None, "path": None, "log": None, "cached": False, "wall_time": 0.0, "macro": {}}
        unplanned = res.key == "?"  # the executor's stand-in for a run that could not even be set up
        rec = {"kind": res.kind, "status": res.status, "reason": res.reason, "key": None if unplanned else res.key,
               "path": None if unplanned else str(res.path), "log": None if unplanned else str(res.log),
               "cached": bool(res.cached),
               "wall_time": float(res.wall_time), "macro": {}}
        if res.cached:
            self.runs_cached += 1
        else:
            self.runs_launched += 1
        if res.status == "ok":
            macro = _parse(res.path)
            if macro.get("status", "ok") != "ok":
                rec["status"], rec["reason"] = "failed", f"parse: {macro.get('reason', '?')}"
            else:
                rec["macro"] = {k: v for k, v in macro.items()
                                if isinstance(v, (int, float)) and not isinstance(v, bool)}
        return rec

    # -- the stages --------------------------------------------------------------------------
    def candidates(self) -> list[Trial]:
        out = []
        for c in self.start.candidates:
            micro = {"rmin": self.start.rmin, "ratio": self.start.ratio, "sigma_cn": c.sigma_cn,
                     "tau_cs": c.tau_cs, "kk": self.start.kk, "E_c": self.start.E_c, "mu": self.start.mu}
            out.append(Trial(c.name, micro, f"analytic: {c.label}", "candidates"))
        return out

    def _strength_tests(self, trials: list[Trial]) -> None:
        self.simulate([(t, kind, self.spec(t.micro, kind)) for t in trials for kind in ("brazilian", "ucs")])

    def run(self) -> dict:
        s, lab = self.s, self.lab
        cands = self.candidates()
        self.trials.extend(cands)
        self.progress(f"simulating {len(cands)} candidate sets (Brazilian + UCS, profile {s.profile})")
        self._strength_tests(cands)
        self.steps.append({"stage": "candidates", "sets": [t.name for t in cands],
                           "text": "Each analytic set simulated as a Brazilian and a UCS test."})

        converged = next((t for t in cands if adjust.within(t.errors(lab), s.tolerance)), None)
        stop_reason = "a candidate is within the tolerance" if converged else None
        base, why = adjust.choose_base([t.view() for t in cands if t.simulated], lab)
        if base is None and converged is None:
            stop_reason = "no candidate set has both sigma_t and fc simulated; nothing to adjust from"
        elif base is not None:
            b = why["sets"][why["chosen"]]
            self.steps.append({
                "stage": "choose ratio", "chosen": why["chosen"], "scores": why,
                "text": (f"fc/sigma_t: lab {why['lab_fc_over_sigma_t']:.3g}; "
                         + ", ".join(f"{n} {v['fc_over_sigma_t']:.3g} (tau_cs/sigma_cn {v['strength_ratio']:.3g})"
                                     for n, v in why["sets"].items())
                         + f". Keep tau_cs/sigma_cn = {b['strength_ratio']:.3g} of {why['chosen']} "
                           "(closest fc/sigma_t).")})
        keep_ratio = why["sets"][why["chosen"]]["strength_ratio"] if base is not None else None
        current = next((t for t in cands if base is not None and t.name == base["name"]), None)

        n = 0
        while converged is None and stop_reason is None:
            if n >= s.max_iter:
                stop_reason = f"max_iter ({s.max_iter}) adjusted sets simulated without meeting the tolerance"
                break
            try:
                micro, deriv = adjust.propose(current.view(), lab, adjust_kk=s.adjust_kk, eq16=self._eq16(),
                                              ratio=keep_ratio, target=s.target,
                                              history=[t.view() for t in self.trials if t.simulated])
            except ValueError as err:
                stop_reason = str(err)
                break
            # "the same set" is judged finer than the tolerance, or a tight tolerance could never be reached
            stall = min(adjust.STALL, s.tolerance / 4)
            repeat = next((t for t in self.trials if adjust.same_set(micro, t.micro, stall)), None)
            if repeat is not None:
                stop_reason = (f"the rule proposes {repeat.name} again (within {stall:.2%}): the model's "
                               f"fc/sigma_t at tau_cs/sigma_cn = {keep_ratio:g} cannot match the lab's closer")
                break
            n += 1
            t = Trial(f"adjusted{n}", micro, f"rule applied to {current.name}", f"adjust {n}", deriv)
            self.trials.append(t)
            self.steps.append({"stage": f"adjust {n}", "set": t.name, "from": current.name,
                               "text": "; ".join(deriv["steps"])})
            self.progress(f"simulating {t.name}: sigma_cn {micro['sigma_cn'] / 1e6:.2f} MPa, "
                          f"tau_cs {micro['tau_cs'] / 1e6:.2f} MPa, E_c {micro['E_c'] / 1e9:.3f} GPa")
            self._strength_tests([t])
            if not all(t.simulated.get(q) for q in adjust.CHECKED):
                stop_reason = f"{t.name}: a run failed, cannot go on adjusting"
                break
            if adjust.within(t.errors(lab), s.tolerance):
                converged = t
            current = t

        final = converged or self._best()
        if final is not None and lab["triaxial"]:
            self.progress(f"simulating {final.name} as {len(lab['triaxial'])} biaxial tests")
            self._triaxial(final)
        return self._report(final, converged, stop_reason or "converged")

    def _eq16(self) -> dict:
        coefs = self.start.provenance.get("E_c", {}).get("coefficients", {})
        return {k: v["value"] for k, v in coefs.items()}

    def _best(self) -> Trial | None:
        # only a set with sigma_t, fc and E simulated can be judged (and be checked in triaxial tests)
        ranked = [t for t in self.trials if math.isfinite(adjust.worst(t.errors(self.lab)))]
        if not ranked:
            return None
        return min(ranked, key=lambda t: adjust.worst(t.errors(self.lab)))

    def _triaxial(self, final: Trial) -> None:
        wanted = [(final, f"biaxial@{_mpa(tx['confining'])}", self.spec(final.micro, "biaxial", tx["confining"]))
                  for tx in self.lab["triaxial"]]
        self.simulate(wanted)
        self.steps.append({"stage": "triaxial", "set": final.name,
                           "text": f"{final.name} simulated as biaxial tests at the lab's confining stresses."})
        for tx, (_, label, _) in zip(self.lab["triaxial"], wanted):
            peak = final.runs[label]["macro"].get("sigma1_peak")
            final.triaxial.append({"confining": tx["confining"], "peak_lab": tx["peak"], "sigma1_peak": peak,
                                   "error": None if peak is None else peak / tx["peak"] - 1.0, "run": label})

    # -- the report object -------------------------------------------------------------------
    def _report(self, final: Trial | None, converged: Trial | None, stop_reason: str) -> dict:
        lab = self.lab
        runs = [{"set": t.name, "test": label, **rec} for t in self.trials for label, rec in t.runs.items()]
        doc = {
            "name": self.inp.name, "mode": "verified", "tables": self.start.tables,
            "settings": self.s.as_dict(),
            "lab": lab,
            "status": "ok" if not self.failures else "failed",
            "converged": converged is not None,
            "stop_reason": stop_reason,
            "diagnosis": None if converged is not None else adjust.ratio_gap(
                [t.view() for t in self.trials if t.simulated], lab, self.s.tolerance),
            "final": None if final is None else {
                "set": final.name, "micro": final.micro, "simulated": final.simulated,
                "errors": final.errors(lab), "triaxial": final.triaxial,
                "within_tolerance": adjust.within(final.errors(lab), self.s.tolerance)},
            "steps": self.steps,
            "trials": [t.as_dict(lab) for t in self.trials],
            "runs": runs,
            "counts": {"runs": len(runs), "launched": self.runs_launched, "cached": self.runs_cached,
                       "failed": len(self.failures)},
            "failures": self.failures,
            "analytic": self.start.as_dict(),
        }
        return doc

    def close(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True)


def _parse(path) -> dict:
    try:
        return dict(macro_properties(path))
    except Exception as err:  # noqa: BLE001 - one unreadable result is that run's failure
        return {"status": "failed", "reason": f"{type(err).__name__}: {err}"}


def verify(inp: CalibrationInput, start: AnalyticResult, settings: Settings | None = None, **kw) -> dict:
    """The ``verify`` step of ``calibrate.calibrate``: returns the report object (SI)."""
    v = Verification(inp, start, settings or Settings(), **kw)
    try:
        return v.run()
    finally:
        v.close()
