"""The numerical plans A–I and BR as data (``tables/plans/<PLAN>.yaml``) and their expansion into runs.

A plan file holds the paper's text and count, the test, the values it holds fixed and a list of
*blocks*; each block is a set of geometries (a grid or a list of ``[rmin_mm, ratio]``), optional
*cases* (rows of values that go together, e.g. plan C's ``(sigma_cn, tau_cs)`` pairs) and *axes*
(crossed with everything else).  A plan expands to the concatenation of its blocks, in file order.
Values are in the units their names say (``_mm``, ``_MPa``, ``_GPa``); specs come out in SI from
``scenes.test_spec`` so a run's key is the same whoever builds it.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from ..engine import scenes
from ..engine.kinds import KINDS
from ..errors import InputError
from ..paths import PLANS

PLAN_NAMES = ("A", "B", "C", "D", "E", "F", "G", "H", "I", "BR")
LETTERS = PLAN_NAMES[:9]  # what `A..I` ranges over; BR is named on its own

# plan parameter -> (where it goes in the spec, its factor to SI)
PARAMETERS: dict[str, tuple[str, str, float]] = {
    "rmin_mm": ("micro", "rmin", 1e-3),
    "ratio": ("micro", "ratio", 1.0),
    "sigma_cn_MPa": ("micro", "sigma_cn", 1e6),
    "tau_cs_MPa": ("micro", "tau_cs", 1e6),
    "kk": ("micro", "kk", 1.0),
    "E_c_GPa": ("micro", "E_c", 1e9),
    "mu": ("micro", "mu", 1.0),
    "porosity": ("micro", "porosity", 1.0),
    "normal_stress_MPa": ("loading", "normal_stress", 1e6),
    "confining_MPa": ("loading", "confining", 1e6),
}
# tau_cs = strength_ratio * sigma_cn (plan D states strength ratios, not tau_cs)
DERIVED = ("strength_ratio",)
KNOWN = tuple(PARAMETERS) + DERIVED


# --- the file schema (pydantic: unknown keys are errors) --------------------------------------

class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Paper(_Strict):
    text: str
    count: int | None = None
    feeds: list[str] = []


class Cases(_Strict):
    names: list[str]
    values: list[list[float]]


class Block(_Strict):
    geometries: dict[str, list[float]] | list[list[float]] | None = None
    cases: Cases | None = None
    axes: dict[str, list[float]] = {}
    fixed: dict[str, float] = {}


class PlanFile(_Strict):
    plan: str
    title: str
    test: str
    count: int
    paper: Paper
    fixed: dict[str, float] = {}
    # profile -> numerics of every run of the plan at that profile (scenes.NUMERICS_DEFAULTS' names);
    # a profile not named runs the defaults (its run keys are those of a plan without this field)
    numerics: dict[str, dict[str, float]] = {}
    blocks: list[Block]

    @field_validator("numerics")
    @classmethod
    def _numerics(cls, v):
        for profile, values in v.items():
            if profile not in scenes.PROFILES:
                raise ValueError(f"unknown profile {profile!r}; choose one of {', '.join(scenes.PROFILES)}")
            unknown = sorted(set(values) - set(scenes.NUMERICS_DEFAULTS))
            if unknown:
                raise ValueError(f"unknown numerics parameter {unknown[0]!r}; known: "
                                 f"{', '.join(sorted(scenes.NUMERICS_DEFAULTS))}")
        return v

    @field_validator("test")
    @classmethod
    def _test(cls, v):
        if v not in KINDS:
            raise ValueError(f"unknown test {v!r}; choose one of {', '.join(KINDS.names)}")
        return v


@dataclass(frozen=True)
class PlanRun:
    """One run of a plan: its spec (SI, from scenes.test_spec) and its parameters as the plan states them."""

    plan: str
    index: int
    spec: dict
    params: dict = field(default_factory=dict)   # plan units: rmin_mm, ratio, sigma_cn_MPa, ...

    def __iter__(self):
        # `for plan, spec in expand(...)` reads a run as the pair the runner needs
        return iter((self.plan, self.spec))

    @property
    def label(self) -> str:
        return f"{self.plan}#{self.index:03d} {self.spec['kind']} " + " ".join(
            f"{k}={_fmt(v)}" for k, v in self.params.items())


def _fmt(v: float) -> str:
    return f"{v:g}"


# --- loading ------------------------------------------------------------------------------------

def plan_path(name: str, folder: Path | None = None) -> Path:
    return Path(folder or PLANS) / f"{name}.yaml"


@lru_cache(maxsize=None)
def _load_cached(path_str: str, mtime: float) -> PlanFile:
    path = Path(path_str)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as err:
        raise InputError(f"{path}: not valid YAML ({str(err).splitlines()[0]})") from None
    try:
        plan = PlanFile.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise InputError(f"{path}: field {where}: {first['msg']}") from None
    _check_names(plan, path)
    return plan


def load_plan(name: str, folder: Path | None = None) -> PlanFile:
    path = plan_path(name, folder)
    if not path.is_file():
        raise InputError(f"plan {name!r}: no file {path}; plans are {', '.join(PLAN_NAMES)}")
    return _load_cached(str(path), path.stat().st_mtime)


def _check_names(plan: PlanFile, path: Path) -> None:
    def check(names, where):
        for n in names:
            if n not in KNOWN:
                raise InputError(f"{path}: {where}: unknown parameter {n!r}; known: {', '.join(KNOWN)}")
    check(plan.fixed, "fixed")
    for i, b in enumerate(plan.blocks):
        check(b.fixed, f"blocks.{i}.fixed")
        check(b.axes, f"blocks.{i}.axes")
        if b.cases is not None:
            check(b.cases.names, f"blocks.{i}.cases.names")
            for row in b.cases.values:
                if len(row) != len(b.cases.names):
                    raise InputError(f"{path}: blocks.{i}.cases: row {row} has {len(row)} values "
                                     f"for {len(b.cases.names)} names")
        if isinstance(b.geometries, dict):
            if set(b.geometries) != {"rmin_mm", "ratio"}:
                raise InputError(f"{path}: blocks.{i}.geometries: a grid needs exactly rmin_mm and ratio")
        elif b.geometries is not None:
            for g in b.geometries:
                if len(g) != 2:
                    raise InputError(f"{path}: blocks.{i}.geometries: {g} is not [rmin_mm, ratio]")


# --- expansion ----------------------------------------------------------------------------------

def _geometries(block: Block) -> list[dict]:
    g = block.geometries
    if g is None:
        return [{}]
    if isinstance(g, dict):
        return [{"rmin_mm": r, "ratio": q} for r in g["rmin_mm"] for q in g["ratio"]]
    return [{"rmin_mm": r, "ratio": q} for r, q in g]


def _points(block: Block) -> list[dict]:
    cases = [{}] if block.cases is None else [dict(zip(block.cases.names, row))
                                              for row in block.cases.values]
    axes = list(block.axes.items())
    combos = [dict(zip([a for a, _ in axes], vals))
              for vals in itertools.product(*[v for _, v in axes])] if axes else [{}]
    return [{**geo, **case, **combo}
            for geo in _geometries(block) for case in cases for combo in combos]


def _si(x: float) -> float:
    """0.15 mm * 1e-3 is 0.00015000000000000001 in binary: round to 12 digits so the spec (and its key)
    is the one `slt run --rmin 0.15mm` or a hand-written 1.5e-4 gives."""
    return float(f"{x:.12g}")


def spec_of(test: str, params: dict, profile: str = "fast", seed: int = 1, numerics: dict | None = None) -> dict:
    """The test spec of one point of a plan (plan units in, SI spec out); numerics: the plan's at this
    profile (PlanFile.numerics), else the defaults."""
    micro: dict[str, float] = {}
    loading: dict[str, float] = {}
    for name, value in params.items():
        if name in DERIVED:
            continue
        part, key, factor = PARAMETERS[name]
        (micro if part == "micro" else loading)[key] = _si(float(value) * factor)
    if "strength_ratio" in params:
        sigma = micro.get("sigma_cn", scenes.MICRO_DEFAULTS["sigma_cn"])
        micro["tau_cs"] = _si(float(params["strength_ratio"]) * sigma)
    return scenes.test_spec(test, micro, loading, profile=profile, seed=seed, numerics=numerics)


def expand_plan(name: str, profile: str = "fast", seed: int = 1, folder: Path | None = None) -> list[PlanRun]:
    plan = load_plan(name, folder)
    runs: list[PlanRun] = []
    for block in plan.blocks:
        for point in _points(block):
            # the plan's fixed values, then the block's, then the point's own (most specific wins)
            params = {**plan.fixed, **block.fixed, **point}
            ordered = {k: params[k] for k in KNOWN if k in params}
            spec = spec_of(plan.test, ordered, profile, seed, plan.numerics.get(profile))
            runs.append(PlanRun(name, len(runs), spec, ordered))
    if len(runs) != plan.count:
        raise InputError(f"{plan_path(name, folder)}: expands to {len(runs)} runs but says count: "
                         f"{plan.count}; fix the file")
    return runs


def parse_spec(spec_str: str) -> list[str]:
    """``A``, ``A..I``, ``A,C,F``, ``BR``, ``A..C,BR`` -> plan names in order, no repeats."""
    text = (spec_str or "").strip()
    if not text:
        raise InputError("empty plan SPEC; give e.g. A, A..I, A,C,F or BR")
    names: list[str] = []
    for part in text.split(","):
        part = part.strip().upper()
        m = re.fullmatch(r"([A-Z]+)\s*\.\.\s*([A-Z]+)", part)
        if m:
            lo, hi = m.groups()
            if lo not in LETTERS or hi not in LETTERS or LETTERS.index(lo) > LETTERS.index(hi):
                raise InputError(f"plan range {part!r} in SPEC {spec_str!r}: use letters A..I, low to high")
            chosen = LETTERS[LETTERS.index(lo):LETTERS.index(hi) + 1]
        elif part in PLAN_NAMES:
            chosen = (part,)
        else:
            raise InputError(f"unknown plan {part!r} in SPEC {spec_str!r}; plans are {', '.join(PLAN_NAMES)} "
                             "(ranges like A..I, lists like A,C,F)")
        names.extend(n for n in chosen if n not in names)
    return names


def expand(spec_str: str, profile: str = "fast", seed: int = 1, folder: Path | None = None) -> list[PlanRun]:
    """All runs of the plans SPEC names, plan by plan.  Specs are distinct within a plan; plans may share
    specs (e.g. H's mu 1.7 runs are I's kk 3.5 runs), which the runner runs once (same key)."""
    if profile not in scenes.PROFILES:
        raise InputError(f"unknown profile {profile!r}; choose one of {', '.join(scenes.PROFILES)}")
    runs: list[PlanRun] = []
    for name in parse_spec(spec_str):
        runs.extend(expand_plan(name, profile, seed, folder))
    return runs


def describe(name: str, folder: Path | None = None) -> dict[str, Any]:
    """What docs and `--dry-run` show of a plan: title, test, our count and the paper's."""
    plan = load_plan(name, folder)
    return {"plan": plan.plan, "title": plan.title, "test": plan.test, "count": plan.count,
            "paper_count": plan.paper.count, "paper": plan.paper.text, "feeds": plan.paper.feeds}
