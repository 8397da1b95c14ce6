"""What a template's hash covers (engine/template_substance.py): a comment edit keeps every run's key, a
code edit changes it, and the text hashed renders to the same program as the template (no YADE needed)."""

from __future__ import annotations

import ast
import shutil
from pathlib import Path

import pytest

from slt_cli.engine import genesis, identity, scenes, templates
from slt_cli.engine.kinds import KINDS
from slt_cli.engine.spec import canonical_json
from slt_cli.engine.template_substance import substance
from slt_cli.equations import THICKNESS
from slt_cli.paths import TEMPLATES

LOADING = {"tension": {}, "brazilian": {}, "ucs": {}, "shear": {"normal_stress": 5e6},
           "biaxial": {"confining": 1e6}}
TOPS = [f"{k}.py.j2" for k in KINDS.names] + ["packing.py.j2", "two_disk.py.j2"]


def specs() -> list[dict]:
    return [scenes.test_spec(k, profile="smoke", seed=1, loading=LOADING[k]) for k in KINDS.names]


def contexts() -> list[tuple[str, dict]]:
    """(template, context) for every script slt renders, both Brazilian loadings included."""
    out = []
    for spec in specs() + [scenes.test_spec("brazilian", profile="smoke", seed=1, brazilian_loading="walls")]:
        spec = dict(spec, packing_key="0123456789abcdef")
        out.append((scenes.SCENES.template_for(spec), scenes.context(
            spec, output="/o/runs/k/result.h5", packing_path="/o/packings/p/packing.h5", run_key="k",
            template_hash="h")))
    pspec = genesis.packing_spec(width=5e-3, height=5e-3, rmin=2e-4, ratio=1.67, seed=1)
    out.append(("packing.py.j2", scenes.context(pspec, output="/o/packing.h5", packing_path=None,
                                                run_key="p", template_hash="h")))
    out.append(("two_disk.py.j2", {"spec_json": canonical_json({"kind": "two_disk"}), "output": "/o/r.h5",
                                   "template_hash": "h", "thickness": THICKNESS}))
    out.append(("_cbm.py.j2", {"thickness": THICKNESS}))
    return out


def program(text: str) -> str:
    """The script as Python runs it: its syntax tree, the text of bare string statements blanked."""
    tree = ast.parse(text)
    for node in ast.walk(tree):
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            node.value.value = ""
    return ast.dump(tree)


def substance_folder(src: Path, dst: Path) -> Path:
    env = templates.environment(str(src))
    dst.mkdir()
    for path in src.glob("*.j2"):
        (dst / path.name).write_text(substance(env, path.read_text()))
    return dst


def test_the_text_hashed_renders_to_the_same_program_as_each_template(tmp_path):
    stripped = substance_folder(TEMPLATES, tmp_path / "substance")
    for path in TEMPLATES.glob("*.j2"):  # every template was followed (none fell back to its raw text)
        assert (stripped / path.name).read_text() != path.read_text(), path.name
    for name, ctx in contexts():
        full, lean = templates.render(name, ctx), templates.render(name, ctx, str(stripped))
        assert program(lean) == program(full), name
        if not name.startswith("_"):
            assert lean.splitlines()[:2] == full.splitlines()[:2]  # the header lines the runner reads


def copy_with(tmp_path, edits: dict[str, list[tuple[str, str]]]) -> str:
    """A copy of yade_templates with (old, new) replacements per file (each old found exactly once)."""
    root = tmp_path / "templates"
    shutil.copytree(TEMPLATES, root)
    for name, pairs in edits.items():
        text = (root / name).read_text()
        for old, new in pairs:
            assert text.count(old) == 1, (name, old)
            text = text.replace(old, new)
        (root / name).write_text(text)
    return str(root)


COMMENT_EDITS = {
    "_common.py.j2": [
        # a Jinja comment on its own line, and an edited Python comment that holds no tag
        ("# slt-run-key: {{ run_key }}\n", "# slt-run-key: {{ run_key }}\n{# for template authors only #}\n"),
        ("# Cundall local damping (PFC's usual 0.7)", "# local damping, Cundall's"),
        # a multi-line docstring's text
        ('"""Post-peak and strain-limit stop rule on one stress-strain pair.',
         '"""The stop rule (post-peak, strain limit) on one stress-strain pair.\n\n    More words.'),
    ],
    "_cbm.py.j2": [
        # a full-line comment in a function body, trailing blanks, blank lines, a one-line docstring
        ("    O.reset()\n", "    # a fresh scene: nothing of the last one stays\n    O.reset()   \n\n\n"),
        ("# One material per disk: YADE's Ip2 gives", "#   One material per disk, as YADE's Ip2 gives"),
        ('"""A rigid infinite wall."""', '"""An infinite rigid wall (a YADE utils.wall)."""'),
    ],
    "ucs.py.j2": [("# ---- uniaxial compression: two frictionless platens, free sides ----",
                   "# ---- UCS: two frictionless platens; the sides are free ----\n{#\n a Jinja comment\n#}")],
    "packing.py.j2": [("# packing.py.j2 -- specimen genesis (slt).", "# packing.py.j2: specimen genesis (slt).")],
}


def test_a_comment_edit_leaves_every_key_unchanged(tmp_path):
    root = copy_with(tmp_path, COMMENT_EDITS)
    for name in TOPS:
        assert templates.raw_template_hash(name, root) != templates.raw_template_hash(name)  # edited
        assert templates.template_hash(name, root) == templates.template_hash(name), name
    for spec in specs():
        edited, now = identity.plan_run(spec, root), identity.plan_run(spec)
        assert (edited.key, edited.packing.key) == (now.key, now.packing.key)
        assert edited.legacy_key != now.legacy_key  # the old scheme would have orphaned it


@pytest.mark.parametrize("name, old, new, changed", [
    ("_cbm.py.j2", "HUGE = 1e30", "HUGE = 1e31", TOPS),                       # code in the shared include
    ("_common.py.j2", 'return "unknown"', 'return "unknown # version"', TOPS[:5]),  # a '#' in a string
    ("_common.py.j2", "# slt-run-key: {{ run_key }}", "# slt-key: {{ run_key }}", TOPS[:5]),  # a comment with a tag
    ("_common.py.j2", "SEED = {{ seed }}\n", "SEED = {{ seed }}  {# eats the newline #}\n", TOPS[:5]),
    ("ucs.py.j2", "SERIES = Series(", "SERIES  = Series(", ["ucs.py.j2"]),       # spaces inside a line count
    ("_cbm.py.j2", '"""A rigid infinite wall."""', 'f"""A rigid infinite wall."""', TOPS),  # no docstring now
])
def test_a_code_edit_changes_the_key(tmp_path, name, old, new, changed):
    root = copy_with(tmp_path, {name: [(old, new)]})
    for top in TOPS:
        same = templates.template_hash(top, root) == templates.template_hash(top)
        assert same == (top not in changed), top


def check(source: str, expected: str, tmp_path) -> None:
    assert substance(templates.environment(str(tmp_path)), source) == expected


def test_what_looks_like_a_comment_but_is_kept(tmp_path):
    check("#!/usr/bin/env python3\n# gone\nx = 1\n", "#!/usr/bin/env python3\nx = 1\n", tmp_path)
    # inside a string: comment-like lines, blank lines and trailing blanks are the string's text
    check('s = """a  \n# not a comment\n\n"""  # gone\n', 's = """a  \n# not a comment\n\n"""\n', tmp_path)
    check("s = '#' + \"#\"  # gone\n", "s = '#' + \"#\"\n", tmp_path)
    # a raw block's lines are output as they stand; a raw block inside a comment goes with it
    check("{% raw %}\n# kept {{ x }}\n\n{% endraw %}\n# ({% raw %}{{ y }}{% endraw %}) gone\nx = 1\n",
          "{% raw %}\n# kept {{ x }}\n\n{% endraw %}\nx = 1\n", tmp_path)
    # brackets and continuations: a string inside them is an operand, not a statement
    check('f(\n    """kept""",\n)\nx = 1 + \\\n    """kept"""\n', 'f(\n    """kept""",\n)\nx = 1 + \\\n    """kept"""\n',
          tmp_path)
    # a docstring's text goes, the statement stays (a body of only a docstring stays a body)
    check('def f():\n    r"""Text.\n\n    More."""\n', 'def f():\n    ""\n', tmp_path)
    # a block tag on a line left blank stays; the blank line goes
    check("{% if a %}\n# gone\n\nx = 1\n{% endif %}\n", "{% if a %}\nx = 1\n{% endif %}\n", tmp_path)


def test_a_template_the_scan_cannot_follow_is_hashed_whole(tmp_path):
    for source in ("s = 'open\n# c\n", "x = (1\n# c\n", "x = 1)\n# c\n", 's = """never closed\n'):
        check(source, source, tmp_path)
