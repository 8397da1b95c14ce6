"""One table per plan: a row per run with its inputs, macro outputs, status and cost.

``consolidate(plan, out_dir)`` expands the plan, finds each run's ``result.h5`` (by scanning
``out_dir/runs/*/spec.json`` for the same spec, packing key aside, so a changed template
hash does not orphan finished runs; where files do not match, by the runner's key), parses it with ``engine.parse.macro_properties`` and writes
``out_dir/plans/<PLAN>/results.csv``.  Units are in the column names (mm, MPa, GPa, s), as in the plan
files, so the table reads without a legend.  A run without a result file is ``missing``; a file that
does not parse is ``failed`` with the parser's reason; nothing here raises for one bad run.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..engine import identity
from ..engine.kinds import KINDS
from ..engine.parse import macro_properties
from ..engine.spec import canonical_json
from ..errors import ParseError, SltError
from ..files import atomic
from . import definitions

INPUTS = ["rmin_mm", "ratio", "sigma_cn_MPa", "tau_cs_MPa", "strength_ratio", "kk", "E_c_GPa", "mu",
          "porosity", "normal_stress_MPa", "confining_MPa"]
# macro property (SI, parse's name) -> (column, factor from SI): every test kind's outputs
OUTPUTS = KINDS.outputs()
RUN_INFO = ["status", "reason", "wall_time_s", "steps", "coordination", "n_disks", "n_bonds",
            "broken_normal", "broken_shear", "stop_reason"]
COLUMNS = (["plan", "index", "run_key", "kind", "profile", "seed"] + INPUTS
           + [col for col, _ in OUTPUTS.values()] + RUN_INFO + ["result"])
MISSING = "missing"


def row(run: definitions.PlanRun, props: dict, key: str = "", result: str = "") -> dict:
    """The results row of one run from its macro properties (SI, as parse returns them)."""
    s = run.spec
    m, ld = s["micro"], s["loading"]
    out = {
        "plan": run.plan, "index": run.index, "run_key": key, "kind": s["kind"],
        "profile": s["profile"], "seed": s["seed"],
        "rmin_mm": _r(m["rmin"] * 1e3), "ratio": m["ratio"], "sigma_cn_MPa": _r(m["sigma_cn"] * 1e-6),
        "tau_cs_MPa": _r(m["tau_cs"] * 1e-6), "strength_ratio": _r(m["tau_cs"] / m["sigma_cn"]),
        "kk": m["kk"], "E_c_GPa": _r(m["E_c"] * 1e-9), "mu": m["mu"], "porosity": m["porosity"],
        "normal_stress_MPa": _r(ld["normal_stress"] * 1e-6), "confining_MPa": _r(ld["confining"] * 1e-6),
    }
    for name, (col, factor) in OUTPUTS.items():
        v = props.get(name)
        out[col] = float(v) * factor if _finite(v) else math.nan
    out["status"] = str(props.get("status", MISSING))
    out["reason"] = str(props.get("reason", "") or "")
    out["wall_time_s"] = _num(props.get("wall_time"))
    out["steps"] = _num(props.get("steps"))
    out["coordination"] = _num(props.get("coordination"))
    out["n_disks"] = _num(props.get("n_disks"))
    out["n_bonds"] = _num(props.get("n_bonds"))
    # bonds broken in tension and in shear by the end of the run: which failure mode of table 2 won
    out["broken_normal"] = _num(props.get("broken_normal"))
    out["broken_shear"] = _num(props.get("broken_shear"))
    out["stop_reason"] = str(props.get("stop_reason", "") or "")
    out["result"] = result
    return out


def _r(x: float) -> float:
    return float(f"{x:.10g}")  # 0.15000000000000002 -> 0.15: cells key on these values


def _finite(v) -> bool:
    try:
        return v is not None and math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _num(v) -> float:
    return float(v) if _finite(v) else math.nan


def _identity(spec: dict) -> str:
    """What matches a stored spec to a plan's: the test spec without what the runner adds."""
    return canonical_json({k: v for k, v in spec.items() if k != "packing_key"})


def _stored_identity(path: Path) -> str | None:
    """The identity of the run whose result is ``path``: from its folder's spec.json (the statepoint
    the runner writes before the run starts); folders made before spec.json existed keep theirs in
    the result file's ``spec`` attribute, read only then."""
    spec = identity.read_spec(path.parent)
    if spec is None:
        import h5py
        try:
            with h5py.File(path, "r") as h5:
                text = h5.attrs.get("spec", "")
            spec = json.loads(text.decode() if isinstance(text, bytes) else str(text))
        except (OSError, ValueError, AttributeError):
            return None  # unreadable or spec-less files are not ours to match
    return _identity(spec) if isinstance(spec, dict) else None


def _scan(out_dir: Path) -> dict[str, Path]:
    """identity -> result file, for every finished run under out_dir/runs."""
    found: dict[str, Path] = {}
    for path in sorted((out_dir / "runs").glob(f"*/{identity.RESULT}")):
        ident = _stored_identity(path)
        if ident is not None:
            found.setdefault(ident, path)
    return found


def _expected(spec: dict, out_dir: Path) -> tuple[str, Path | None]:
    """The runner's own key and result path (slow: it hashes the templates), for files the scan
    could not match by their spec attribute."""
    try:
        planned = identity.plan_run(spec)
        return planned.key, planned.result_path(out_dir)
    except (SltError, OSError):
        return "", None


def _broken(path: Path) -> dict:
    """Final broken-bond counts from /series (not part of parse's macro properties)."""
    import h5py

    out = {}
    with h5py.File(path, "r") as h5:
        series = h5.get("series")
        for name in ("broken_normal", "broken_shear"):
            if series is not None and name in series and len(series[name]):
                out[name] = float(series[name][-1])
    return out


def _props(path: Path) -> dict:
    try:
        props = dict(macro_properties(path))
        props.update(_broken(path))
        return props
    except SltError as err:
        return {"status": "failed", "reason": f"parse: {err}"}
    except Exception as err:  # a corrupt file must not stop the table
        return {"status": "failed", "reason": f"parse: {type(err).__name__}: {err}"}


def collect(plan: str, out_dir, profile: str | None = None, seed: int = 1, plans_folder=None):
    """The results table of one plan (a pandas DataFrame), without writing it.

    ``profile=None`` takes the profile whose runs are present (the most found; ``fast`` if none), so
    a caller that does not know how the plan was run still gets its table."""
    import pandas as pd

    out_dir = Path(out_dir)
    scanned = _scan(out_dir) if (out_dir / "runs").is_dir() else {}
    if profile is None:
        profiles = ("fast", "smoke", "paper")
        expansions = {p: definitions.expand_plan(plan, profile=p, seed=seed, folder=plans_folder)
                      for p in profiles}
        profile = max(profiles, key=lambda p: sum(_identity(r.spec) in scanned for r in expansions[p]))
        runs = expansions[profile]
    else:
        runs = definitions.expand_plan(plan, profile=profile, seed=seed, folder=plans_folder)
    # files whose spec attribute matched no run of this plan: perhaps a spec stored in another form;
    # then ask the runner where each missing run would be (costly, so only then)
    matched = {_identity(r.spec) for r in runs} & set(scanned)
    unmatched = len(scanned) > len(matched)
    rows = []
    for run in runs:
        path = scanned.get(_identity(run.spec))
        key = path.parent.name if path is not None else ""
        if path is None and unmatched:
            key, path = _expected(run.spec, out_dir)
        if path is None or not path.exists():
            rows.append(row(run, {"status": MISSING, "reason": "no result.h5 yet"}, key=key))
            continue
        rows.append(row(run, _props(path), key=key, result=str(path.relative_to(out_dir))))
    return pd.DataFrame(rows, columns=COLUMNS)


def results_path(plan: str, out_dir) -> Path:
    return Path(out_dir) / "plans" / plan / "results.csv"


def consolidate(plan: str, out_dir, profile: str | None = None, seed: int = 1, plans_folder=None):
    """Collect one plan's runs and write out_dir/plans/<PLAN>/results.csv; returns the DataFrame.
    ``plans_folder`` reads the plan from another folder than tables/plans (tests, custom plans)."""
    return write(collect(plan, out_dir, profile=profile, seed=seed, plans_folder=plans_folder), plan, out_dir)


def write(frame, plan: str, out_dir):
    """Write a plan's table to out_dir/plans/<PLAN>/results.csv (atomically); returns the frame."""
    path = results_path(plan, out_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic(path) as tmp:  # a reader never sees half a table
        frame.to_csv(tmp, index=False)
    return frame


def stored_path(plan: str, out_dir) -> Path | None:
    """The plan's results.csv, or its gzipped copy (results.csv.gz, as tables/yade/plans keeps them)."""
    path = results_path(plan, out_dir)
    gz = path.with_name(path.name + ".gz")
    return path if path.is_file() else gz if gz.is_file() else None


def read(plan: str, out_dir):
    """A plan's results.csv (or results.csv.gz) as written by consolidate (reason/result as text, blanks
    kept).  A damaged table (empty, header only, malformed, columns missing) is a ParseError naming it."""
    import pandas as pd

    path = stored_path(plan, out_dir) or results_path(plan, out_dir)
    try:
        frame = pd.read_csv(path, keep_default_na=True,
                            dtype={"reason": str, "result": str, "run_key": str, "status": str})
    except pd.errors.EmptyDataError:
        raise ParseError(f"{path}: empty file; delete it, or rerun `slt run-plan {plan}` to rewrite it") from None
    except (pd.errors.ParserError, ValueError, UnicodeDecodeError) as err:
        raise ParseError(f"{path}: not a results table ({_first_line(err)}); delete it, or rerun "
                         f"`slt run-plan {plan}` to rewrite it") from None
    missing = [c for c in ["kind", "status", *INPUTS] if c not in frame.columns]
    if missing:
        raise ParseError(f"{path}: missing column(s) {', '.join(missing)}; not a table `slt run-plan` wrote")
    if frame.empty:
        raise ParseError(f"{path}: header only, no runs; delete it, or rerun `slt run-plan {plan}`")
    for col in INPUTS:
        if not pd.api.types.is_numeric_dtype(frame[col]):
            bad = next(v for v in frame[col] if _not_number(v))
            raise ParseError(f"{path}: column {col}: {bad!r} is not a number")
    return frame


def _first_line(err: Exception) -> str:
    return " ".join(str(err).split())[:120] or type(err).__name__


def _not_number(value) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return True
    return False


def summary(frame) -> dict:
    """Counts by status, for the line `run-plan` and `fit` print."""
    counts = frame["status"].value_counts().to_dict()
    return {"runs": int(len(frame)), **{str(k): int(v) for k, v in counts.items()}}
