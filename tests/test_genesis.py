"""Packing specs, template contexts and the rendered genesis / CBM scripts (no YADE needed).

Golden files: tests/golden/packing.py, tests/golden/two_disk.py (regenerate: SLT_UPDATE_GOLDEN=1;
the policy is tests/golden_files.py's: the CBM include is cut out).
"""

from __future__ import annotations

import ast
import json
import re

import pytest
from jinja2 import meta

from golden_files import check, cut_cbm
from slt_cli.engine import genesis
from slt_cli.engine.identity import plan_packing
from slt_cli.engine.spec import canonical_json
from slt_cli.engine.templates import environment, render, template_hash
from slt_cli.equations import THICKNESS
from slt_cli.errors import InputError
from slt_cli.paths import TEMPLATES
from yade_helpers import packing_context

PAPER = dict(width=50e-3, height=50e-3, rmin=0.2e-3, ratio=1.67)


def test_packing_spec_fills_every_default_and_is_json():
    spec = genesis.packing_spec(**PAPER, seed=3)
    assert spec["kind"] == "packing" and spec["seed"] == 3
    assert set(genesis.GENESIS_DEFAULTS) <= set(spec)
    assert json.loads(canonical_json(spec)) == spec


def test_packing_spec_keys_differ_by_seed_and_porosity_not_by_key_order():
    a = genesis.packing_spec(**PAPER, seed=1)
    b = genesis.packing_spec(**PAPER, seed=2)
    c = genesis.packing_spec(**PAPER, seed=1, porosity=0.17)
    assert len({plan_packing(x).key for x in (a, b, c)}) == 3
    assert plan_packing(dict(reversed(list(a.items())))).key == plan_packing(a).key


def test_genesis_friction_is_held_only_when_not_zero_and_not_for_a_lattice():
    plain = genesis.packing_spec(**PAPER, seed=1)
    assert "genesis_friction" not in plain
    assert genesis.packing_spec(**PAPER, seed=1, genesis_friction=0.0) == plain
    rough = genesis.packing_spec(**PAPER, seed=1, genesis_friction=0.5)
    assert rough["genesis_friction"] == 0.5 and plan_packing(rough).key != plan_packing(plain).key
    with pytest.raises(InputError, match="genesis-friction"):
        genesis.packing_spec(width=8e-3, height=8e-3, rmin=0.2e-3, ratio=1.0, lattice="hex",
                             genesis_friction=0.5)


@pytest.mark.parametrize("kw, field", [
    (dict(width=-1.0), "size"), (dict(rmin=0.0), "rmin"), (dict(ratio=0.5), "ratio"),
    (dict(porosity=0.5), "porosity"), (dict(porosity=0.2), "porosity"), (dict(porosity=0.05), "porosity"), (dict(rmin=5e-3), "too big"), (dict(shrinkk=0.5), "shrinkk"),
])
def test_packing_spec_rejects_bad_input_with_one_line(kw, field):
    args = {**PAPER, **kw}
    extra = {k: args.pop(k) for k in list(args) if k not in PAPER}
    with pytest.raises(InputError) as err:
        genesis.packing_spec(**args, **extra)
    assert field in str(err.value) and "\n" not in str(err.value)


def test_estimate_disks_for_the_paper_specimen():
    # 50 x 50 mm, Rmin 0.2 mm, ratio 1.67, porosity 0.16: mean disk area pi*(a^2+ab+b^2)/3
    n = genesis.estimate_disks(**PAPER)
    a, b = 0.2e-3, 0.334e-3
    assert n == round(0.84 * 2.5e-3 / (3.141592653589793 * (a * a + a * b + b * b) / 3))
    assert 9000 < n < 9400


def _render_packing(tmp_path):
    spec = genesis.packing_spec(width=8e-3, height=8e-3, rmin=0.2e-3, ratio=1.67, seed=1)
    return render("packing.py.j2", packing_context(spec, "/abs/out/packing.h5")), spec


def test_rendered_packing_script_header_and_spec(tmp_path):
    text, spec = _render_packing(tmp_path)
    lines = text.splitlines()
    assert lines[0] == "# slt-spec: " + canonical_json(spec)
    assert lines[1] == "# slt-output: /abs/out/packing.h5"
    ast.parse(text)  # valid Python
    assert packing_context(spec, "x")["template_hash"] == template_hash("packing.py.j2")


def test_template_hash_covers_the_cbm_include():
    # editing _cbm.py.j2 must invalidate packings and tests: it is part of the hash
    from slt_cli.engine.templates import _template_names, environment
    names: set[str] = set()
    _template_names(environment(), "packing.py.j2", names)
    assert "_cbm.py.j2" in names


FORBIDDEN = re.compile(r"\b(socket|xmlrpc|http\.server|socketserver|yade\.remote|asyncio|multiprocessing)\b")


def _imports(text: str) -> set[str]:
    mods = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            mods |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            mods.add(node.module.split(".")[0])
    return mods


@pytest.mark.parametrize("name", ["_cbm.py.j2", "packing.py.j2", "two_disk.py.j2"])
def test_scripts_import_only_yade_numpy_h5py_and_stdlib_and_open_no_socket(tmp_path, name):
    text = (TEMPLATES / name).read_text()
    assert not FORBIDDEN.search(text), FORBIDDEN.search(text).group(0)
    if name == "packing.py.j2":
        text, _ = _render_packing(tmp_path)
    else:
        text = render(name, {"spec_json": "{}", "output": "/x.h5", "template_hash": "h",
                             "thickness": THICKNESS})
    assert _imports(text) <= {"math", "numpy", "yade", "h5py", "json", "os", "sys", "time"}, _imports(text)


def test_cbm_include_needs_only_the_thickness_and_renders_to_plain_python():
    source = (TEMPLATES / "_cbm.py.j2").read_text()
    # the moment lever's two values are optional (absent: the plain CBM, not a line of the lever's)
    assert meta.find_undeclared_variables(environment().parse(source)) == {"thickness", "rolling_stiffness",
                                                                          "rolling_friction"}
    assert "{{" not in (TEMPLATES / "_cbm_state.py.j2").read_text()
    text = render("_cbm.py.j2", {"thickness": 0.5})
    assert "\nT = 0.5 " in text and text.rstrip().endswith("(length * T)")  # _cbm_state pasted at its end
    ast.parse(text)
    assert text == render("_cbm.py.j2", {"thickness": 0.5, "rolling_stiffness": 0.0, "rolling_friction": 0.0})
    moments = render("_cbm.py.j2", {"thickness": 0.5, "rolling_stiffness": 1.0, "rolling_friction": 0.5})
    assert "\nALPHA_KR = 1.0\n" in moments and "ALPHA_KR" not in text
    ast.parse(moments)


def test_golden_packing_script(tmp_path):
    text, _ = _render_packing(tmp_path)
    # the run key and template hash lines depend on every template's text: compare the rest
    text = re.sub(r'(TEMPLATE_HASH|RUN_KEY) = "[0-9a-f]+"', r'\1 = "<hash>"', text)
    check("packing.py", cut_cbm(text, THICKNESS))


def test_golden_two_disk_script():
    spec = {"kind": "two_disk", "r1": 2e-4, "r2": 3e-4, "E_c": 1e10, "kk": 3.5, "sigma_cn": 2e7,
            "tau_cs": 5e7, "mu": 0.5, "density": 2650.0}
    text = render("two_disk.py.j2", {"spec_json": canonical_json(spec), "output": "/abs/td.h5",
                                     "template_hash": "<hash>", "thickness": THICKNESS})
    check("two_disk.py", cut_cbm(text, THICKNESS))
