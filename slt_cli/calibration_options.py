"""The ``options`` block of the calibration YAML: how to calibrate (targets, priority, tolerance, bond range,
seeds, budget, tables, profile).  Part of the schema of ``inputs.py``, which re-exports it."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, field_validator
from pydantic_core import PydanticCustomError

from .equations import BOND_RANGE_MAX
from .units import FRICTION_MAX, short_repr


def parse_tolerance(value) -> float:
    """A relative tolerance: 0.1 or "10%" (a plain number >= 1 is refused: write the % sign)."""
    text = str(value).strip() if not isinstance(value, bool) else ""
    try:
        v = float(text[:-1]) / 100.0 if text.endswith("%") else float(text)
    except ValueError:
        raise PydanticCustomError("type", "must be a fraction such as 0.1 or a percentage such as '10%', "
                                  "got {v!r}", {"v!r": short_repr(value)}) from None
    if not 0 < v < 1:
        raise PydanticCustomError("range", "must be within (0, 1) as a fraction, or (0%, 100%), got {v}",
                                  {"v": short_repr(value).strip("'")})
    return v


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# The calibration's targets: one per lab property (each triaxial peak is its own target of kind
# "triaxial"); the order of PRIORITY is what is given up first when the model cannot meet them all (last).
TARGET_NAMES = ("E", "nu", "fc", "triaxial", "c", "phi", "sigma_t")
PRIORITY = TARGET_NAMES


def _names(value, what: str) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [v.strip() for v in value.split(",") if v.strip()]
    if not isinstance(value, (list, tuple)) or not value:
        raise PydanticCustomError("type", "must be a non-empty list of {w} ({n}), got {v!r}",
                                  {"w": what, "n": ", ".join(TARGET_NAMES), "v!r": short_repr(value)})
    out = []
    for v in value:
        if v not in TARGET_NAMES:
            raise PydanticCustomError("value", "unknown {w} {v!r} (choose from {n})",
                                      {"w": what.rstrip("s"), "v!r": short_repr(v), "n": ", ".join(TARGET_NAMES)})
        if v in out:
            raise PydanticCustomError("value", "{v!r} is given twice", {"v!r": short_repr(v)})
        out.append(v)
    return tuple(out)


class Options(Strict):
    """How to calibrate; every field has a default."""

    mu: float = 1.7  # start of the mu lever (section 4 step 4: the paper keeps 1.7)
    tables: str = "auto"  # 'auto' (yade if fitted at the run's profile, else paper), 'paper', 'yade', a folder
    profile: str = "fast"  # specimen size profile of the simulation check (engine/scenes.py)
    seed: int = 1
    # the simulation loop (slt_cli/calibrate/verify.py, solver.py)
    tolerance: float = 0.10  # |sim - lab|/lab allowed for every target (a fraction, or "10%")
    targets: tuple[str, ...] | None = None  # restrict the targets (default: every lab property given)
    priority: tuple[str, ...] = PRIORITY  # given up from the end when the model cannot meet them all
    max_iter: int = 8  # solver iterations (one simulated set each) after the candidates
    max_runs: int = 30  # budget: every run (candidates, iterations, biaxials, seed replicates)
    seeds: int = 2  # packing seeds the final set is run on (seed, seed + 1, ...): mean +- spread
    adjust_kk: bool = True  # kk is a lever tied to nu (eq. 19)
    bond_range: float | Literal["auto"] = "auto"  # gamma: bond pairs with gap <= gamma (R1 + R2); auto: only when needed
    # iterate at a cheaper profile with its measured bias, finish at `profile` (calibrate/approach.py):
    # auto (smoke for fast, fast for paper, none for smoke), none, or a profile
    approach: str = "none"  # opt-in: on the sandstone with a bond range it missed four targets (docs/validation.md)
    approach_runs: int = 40  # run budget at the approach's profile

    @field_validator("approach")
    @classmethod
    def _approach(cls, v):
        from .engine.scenes import PROFILES

        if v not in ("auto", "none", *PROFILES):
            raise PydanticCustomError("value", "unknown approach {v!r}; choose auto, none or one of {p}",
                                      {"v!r": repr(v), "p": ", ".join(PROFILES)})
        return v

    @field_validator("targets", mode="before")
    @classmethod
    def _targets(cls, v):
        return None if v is None else _names(v, "targets")

    @field_validator("priority", mode="before")
    @classmethod
    def _priority(cls, v):
        given = _names(v, "priority names")
        return given + tuple(n for n in PRIORITY if n not in given)

    @field_validator("bond_range", mode="before")
    @classmethod
    def _bond_range(cls, v):
        if v == "auto":
            return v
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise PydanticCustomError("type", "must be 0, auto or a number in [0, {m}], got {v!r}",
                                      {"m": f"{BOND_RANGE_MAX:g}", "v!r": short_repr(v)})
        if not 0 <= v <= BOND_RANGE_MAX:
            raise PydanticCustomError(
                "range", "must be within [0, {m}] (the bond ranges measured stable; docs/stability.md), "
                "got {v}", {"m": f"{BOND_RANGE_MAX:g}", "v": f"{v:g}"})
        return float(v)

    @field_validator("max_runs", "seeds", "max_iter", "seed", "approach_runs")
    @classmethod
    def _counts(cls, v, info):
        from .engine.scenes import SEED_MAX

        low = 1 if info.field_name in ("max_runs", "seeds", "approach_runs") else 0
        if v < low:
            raise PydanticCustomError("range", "must be >= {low}, got {v}", {"low": low, "v": short_repr(v)})
        if v > SEED_MAX:  # a count or a seed this large is a typo (a 30-digit seed crashed in HDF5)
            raise PydanticCustomError("range", "must be at most {high}, got {v}",
                                      {"high": SEED_MAX, "v": short_repr(v)})
        return v

    @field_validator("profile")
    @classmethod
    def _profile(cls, v):
        from .engine.scenes import PROFILES

        if v not in PROFILES:
            raise PydanticCustomError("value", "unknown profile {v!r}; choose one of {p}",
                                      {"v!r": short_repr(v), "p": ", ".join(PROFILES)})
        return v

    @field_validator("tolerance", mode="before")
    @classmethod
    def _tolerance(cls, v):
        return parse_tolerance(v)

    @field_validator("mu")
    @classmethod
    def _mu(cls, v):
        if not v > 0:  # NaN too
            raise PydanticCustomError("range", "must be > 0, got {v}", {"v": f"{v:g}"})
        if v > FRICTION_MAX:
            raise PydanticCustomError("range", "implausibly large friction coefficient {v}; at most {m}",
                                      {"m": f"{FRICTION_MAX:g}", "v": f"{v:g}"})
        return v
