"""Render YADE scripts from the Jinja2 templates in ``yade_templates/``.

StrictUndefined: a parameter missing from the context is an error at render time,
never a silently empty value in a simulation script.  A template's hash covers the
substance (``template_substance``: the text without comments, trailing blanks and
docstring texts) of the template and of every template it includes or extends, so
editing a shared block's code invalidates exactly the runs that used it, and editing a
comment invalidates none.  ``raw_template_hash`` is the previous scheme (the raw text),
kept to find the folders made under it (``adoption``).
"""

from __future__ import annotations

import hashlib
import os
from functools import lru_cache
from pathlib import Path

import jinja2
from jinja2 import meta

from .. import paths
from .template_substance import substance
from ..errors import SetupError


@lru_cache(maxsize=None)
def environment(root: str | None = None) -> jinja2.Environment:
    folder = Path(root) if root else paths.TEMPLATES
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(folder)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )


def _template_names(env: jinja2.Environment, name: str, seen: set[str]) -> None:
    if name in seen:
        return
    seen.add(name)
    source, _, _ = env.loader.get_source(env, name)
    for child in meta.find_referenced_templates(env.parse(source)):
        if child is not None:
            _template_names(env, child, seen)


def _folder_state(root: str | None) -> tuple:
    folder = Path(root) if root else paths.TEMPLATES
    try:
        entries = [(e.name, e.stat()) for e in os.scandir(folder) if e.is_file()]
    except OSError:
        return ()
    return tuple(sorted((name, st.st_mtime_ns, st.st_size) for name, st in entries))


def template_hash(name: str, root: str | None = None) -> str:
    """sha256 over the substance of the template and of everything it references, in name order."""
    # Cached on the folder's mtimes: a plan computes thousands of keys, and parsing
    # the templates for each costs more than the rest of the dry run.
    return _template_hash(name, root, _folder_state(root), True)


def raw_template_hash(name: str, root: str | None = None) -> str:
    """The previous scheme: sha256 over the raw text of the same templates (the legacy keys)."""
    return _template_hash(name, root, _folder_state(root), False)


def template_hashes(name: str, root: str | None = None) -> tuple[str, str]:
    """(template_hash, raw_template_hash) of one template, the folder looked at once."""
    state = _folder_state(root)
    return _template_hash(name, root, state, True), _template_hash(name, root, state, False)


@lru_cache(maxsize=512)
def _template_hash(name: str, root: str | None, state: tuple, of_substance: bool) -> str:
    env = environment(root)
    try:
        names: set[str] = set()
        _template_names(env, name, names)
    except jinja2.TemplateNotFound as err:
        raise SetupError(f"YADE template {err.name!r} not found in {paths.TEMPLATES}") from err
    digest = hashlib.sha256()
    for n in sorted(names):
        text = _substance(n, root, state) if of_substance else env.loader.get_source(env, n)[0]
        digest.update(n.encode() + b"\0" + text.encode() + b"\0")
    return digest.hexdigest()


@lru_cache(maxsize=256)
def _substance(name: str, root: str | None, _state: tuple) -> str:
    """One template's substance, once per folder state (the includes are shared by every script)."""
    env = environment(root)
    return substance(env, env.loader.get_source(env, name)[0])


def render(name: str, context: dict, root: str | None = None) -> str:
    env = environment(root)
    try:
        return env.get_template(name).render(**context)
    except jinja2.TemplateNotFound as err:
        raise SetupError(f"YADE template {err.name!r} not found in {paths.TEMPLATES}") from err
    except jinja2.UndefinedError as err:
        raise SetupError(f"template {name}: {err.message}; the scene context lacks it") from err
