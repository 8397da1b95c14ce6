"""A tiny stand-in for the runner's registry of test kinds (``slt_cli.engine.scenes.SCENES``) over the
fixture templates in ./templates.

Tests hand ``KINDS`` to the runner (``kinds=scene.KINDS``), to the executor, or to the CLI
(``CliRunner().invoke(cli, args, obj={"kinds": scene.KINDS})``), so the runner's tests depend only on
the registry's contract (docs/architecture.md), not on the real scenes' current state.
"""

from __future__ import annotations

import json
from pathlib import Path

TEMPLATES = Path(__file__).resolve().parent / "templates"

MICRO = {"rmin": 2e-4, "ratio": 1.67, "sigma_cn": 2e7, "tau_cs": 5e7, "kk": 3.5, "E_c": 1e10,
         "mu": 1.7, "porosity": 0.16, "density": 2650.0, "damping": 0.7}
SIZES = {"tension": (0.05, 0.1)}


def make_spec(kind: str = "tension", seed: int = 1, profile: str = "smoke", loading=None, **micro) -> dict:
    return {"kind": kind, "profile": profile, "seed": int(seed),
            "micro": {**MICRO, **{k: float(v) for k, v in micro.items()}},
            "loading": {"confining": 0.0, "normal_stress": 0.0, **(loading or {})}}


def packing_spec(spec: dict) -> dict:
    width, height = SIZES.get(spec["kind"], (0.05, 0.05))
    m = spec["micro"]
    return {"kind": "packing", "width": width, "height": height, "rmin": m["rmin"],
            "ratio": m["ratio"], "porosity": m["porosity"], "seed": spec["seed"]}


def template_for(spec: dict) -> str:
    return "packing.py.j2" if spec["kind"] == "packing" else "test.py.j2"


def context(spec, output, packing_path, run_key, template_hash) -> dict:
    return {"spec_json": json.dumps(spec, sort_keys=True, separators=(",", ":")),
            "output": output, "packing_path": packing_path, "run_key": run_key,
            "template_hash": template_hash}


class FakeKinds:
    """The three calls the runner makes of a registry, over the fixture templates."""

    packing_spec = staticmethod(packing_spec)
    template_for = staticmethod(template_for)
    context = staticmethod(context)


KINDS = FakeKinds()
