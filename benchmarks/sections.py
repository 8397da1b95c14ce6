"""Sections of docs/benchmarks.md that a script other than benchmarks/run.py writes.

Each lives between `<!-- NAME:begin -->` and `<!-- NAME:end -->`; run.py rewrites the document from its
measurements and keeps every such section as it was (kept_sections), and the script that owns a section
replaces it in place (splice), or appends it the first time.
"""

from __future__ import annotations

import re
from pathlib import Path

_BLOCK = re.compile(r"<!-- ([a-z_]+):begin -->\n.*?<!-- \1:end -->\n?", re.S)


def markers(name: str) -> tuple[str, str]:
    return f"<!-- {name}:begin -->", f"<!-- {name}:end -->"


def block(name: str, lines: list[str]) -> str:
    begin, end = markers(name)
    return "\n".join([begin, *lines]).rstrip("\n") + "\n\n" + end + "\n"


def _with(text: str, name: str, section: str) -> str:
    begin, end = markers(name)
    if begin in text and end in text:
        i, j = text.index(begin), text.index(end) + len(end)
        return text[:i] + section.rstrip("\n") + text[j:]
    return text.rstrip("\n") + "\n\n" + section


def splice(doc: Path, name: str, lines: list[str]) -> None:
    """Put section NAME (its lines, the first a '## ' header) into doc, replacing its old text."""
    doc = Path(doc)
    doc.write_text(_with(doc.read_text() if doc.exists() else "", name, block(name, lines)))


def publish(lines: list[str], doc: Path | None, name: str) -> int:
    """A section script's last step: print the section, and splice it into doc when one is given."""
    print("\n".join(lines))
    if doc:
        splice(doc, name, lines)
    return 0


def kept_sections(doc: Path, new_text: str) -> str:
    """new_text with every marked section of the document at doc, as it was there."""
    old = Path(doc).read_text() if Path(doc).exists() else ""
    for m in _BLOCK.finditer(old):
        new_text = _with(new_text, m.group(1), m.group(0))
    return new_text
