"""The substance of a template: its text without what cannot change what a rendered script does.

A run's key holds its template's hash (``templates.template_hash``), so an edit of a comment must not
change it: it would orphan every finished run of a campaign.  ``substance(env, source)`` reads the
template with Jinja's own lexer, then follows the Python it renders with a small scanner that knows
Python's strings, brackets and line continuations, and drops

- Jinja comments (``{# ... #}``), as rendering does;
- Python comments, whole-line and trailing (a ``#`` inside a string is code, not a comment);
- trailing whitespace and the lines left blank (never inside a multi-line string);
- the text of a bare string statement (a docstring, or a no-op string) of plain or raw quotes: it
  becomes ``""``, so the statement stays (a body holding only a docstring stays a body).

Everything else is kept verbatim, Jinja tags included.  Kept although they look like comments: a
comment holding a Jinja expression or block (``# slt-spec: {{ spec_json }}``: the runner reads it), a
shebang, and every line inside a ``{% raw %}`` block.  A template the scan cannot follow (an
unterminated string, unbalanced brackets) is its raw text: hashed whole, never wrongly stripped.
"""

from __future__ import annotations

import jinja2

DATA, TAG, RAW_BEGIN, RAW_END = "data", "tag", "raw_begin", "raw_end"
STRING_PREFIXES = ("", "r", "u", "R", "U")  # str constants; b'' and f'' strings are kept whole
EMPTY_STRING = [(DATA, '"', False), (DATA, '"', False)]


class _Unfollowed(Exception):
    """The scanner lost Python's structure: hash the template's raw text instead."""


def substance(env: jinja2.Environment, source: str) -> str:
    """``source`` (a template's text) without its comments, trailing blanks and docstring texts."""
    try:
        return _text(_lines(_python_tokens(_cells(env, source))))
    except (_Unfollowed, jinja2.TemplateSyntaxError):
        return source


# -- Jinja's view: data characters, tags as single cells, raw blocks marked --------------------
def _cells(env: jinja2.Environment, source: str) -> list[tuple[str, str, bool]]:
    """(kind, text, inside raw) per data character; a variable or block tag is one TAG cell."""
    cells: list[tuple[str, str, bool]] = []
    raw = False
    tag: list[str] = []
    for _, kind, value in env.lex(env.preprocess(source)):
        if kind.startswith(("comment", "linecomment")):
            continue  # Jinja comments never reach a script
        if kind in (RAW_BEGIN, RAW_END):
            cells.append((kind, value, False))
            raw = kind == RAW_BEGIN
        elif kind == "data":
            cells.extend((DATA, c, raw) for c in value)
        else:
            tag.append(value)
            if kind in ("variable_end", "block_end", "linestatement_end"):
                cells.append((TAG, "".join(tag), False))
                tag = []
    if tag:
        raise _Unfollowed("a tag without its end")
    return cells


# -- Python's view: tokens of cells ------------------------------------------------------------
def _python_tokens(cells) -> list[tuple[str, list]]:
    """(kind, cells): nl, ws, comment, string, word, open, close, cont, tag, raw_begin/raw_end, other."""
    n = len(cells)

    def char(j):
        return cells[j][1] if j < n and cells[j][0] == DATA else None

    toks: list[tuple[str, list]] = []
    i = 0
    while i < n:
        kind, c, _ = cells[i]
        j = i + 1
        if kind != DATA:
            toks.append((kind, cells[i:j]))
            i = j
            continue
        if c == "\n":
            tok = "nl"
        elif c in " \t\f":
            while char(j) in (" ", "\t", "\f"):
                j += 1
            tok = "ws"
        elif c == "#":
            while j < n and char(j) != "\n":
                j += 1
            tok = "comment"
        elif c in "'\"":
            j, tok = _string_end(cells, i, char), "string"
        elif c == "\\" and char(j) == "\n":
            j, tok = j + 1, "cont"
        elif c in "([{":
            tok = "open"
        elif c in ")]}":
            tok = "close"
        elif c.isalnum() or c == "_":
            while (char(j) or " ").isalnum() or char(j) == "_":
                j += 1
            tok = "word"
        else:
            tok = "other"
        toks.append((tok, cells[i:j]))
        i = j
    return toks


def _string_end(cells, i, char) -> int:
    """The index after the string literal that opens at cells[i] (tags inside it are part of it)."""
    quote = cells[i][1]
    delim = quote * 3 if char(i + 1) == quote and char(i + 2) == quote else quote
    j = i + len(delim)
    while j < len(cells):
        c = char(j)
        if c == "\\":
            j += 2
        elif c == "\n" and len(delim) == 1:
            raise _Unfollowed("a one-line string runs past its line")
        elif c == quote and all(char(j + k) == quote for k in range(len(delim))):
            return j + len(delim)
        else:
            j += 1
    raise _Unfollowed("an unterminated string")


# -- lines: what is dropped --------------------------------------------------------------------
def _lines(toks) -> list[list[tuple[str, list]]]:
    """The kept tokens, line by line (each line with its newline, unless the line was dropped)."""
    lines, line = [], []
    for tok in toks:
        line.append(tok)
        if tok[0] == "nl":
            lines.append(line)
            line = []
    if line:
        lines.append(line)
    kept, depth = [], 0
    for index, line in enumerate(lines):
        logical_start = depth == 0  # a backslash continuation is inside its line: its token holds the newline
        for kind, _ in line:
            depth += (kind == "open") - (kind == "close")
            if depth < 0:
                raise _Unfollowed("a bracket closed that never opened")
        if _inside_raw(line):
            kept.append(line)  # a raw block's text is output as it stands: not ours to judge
            continue
        line = [t for t in line if not _droppable_comment(t, first=index == 0 and t is line[0])]
        if logical_start:
            line = _blank_bare_string(line)
        line = _without_trailing_ws(line)
        if all(kind in ("ws", "nl", TAG, RAW_BEGIN, RAW_END) and not _outputs(kind, cells)
               for kind, cells in line):
            line = [t for t in line if t[0] in (TAG, RAW_BEGIN, RAW_END)]  # a blank line: its tags only
        kept.append(line)
    if depth != 0:
        raise _Unfollowed("brackets left open")
    return kept


def _inside_raw(line) -> bool:
    first = next((cells for kind, cells in line if kind not in (TAG, RAW_BEGIN, RAW_END)), None)
    return bool(first) and first[0][2]


def _outputs(kind, cells) -> bool:
    """A variable tag writes into the line ({{ x }}); a block tag ({% if %}) and raw markers do not."""
    return kind == TAG and cells[0][1].startswith("{{")


def _droppable_comment(tok, first: bool) -> bool:
    kind, cells = tok
    if kind != "comment" or cells[0][2]:
        return False
    if first and "".join(c[1] for c in cells[:2]) == "#!":
        return False  # a shebang
    if any(c[0] == TAG for c in cells):
        return False  # a comment that renders context (the header lines the runner reads)
    opened = 0
    for c in cells:
        opened += (c[0] == RAW_BEGIN) - (c[0] == RAW_END)
        if opened < 0:
            return False
    return opened == 0  # a raw block inside the comment, begun and ended there, goes with it


def _blank_bare_string(line):
    """A line that is one string statement (after its indent: prefix, string, blanks): text -> ""."""
    code = [i for i, (kind, _) in enumerate(line) if kind not in ("ws", "nl", "comment")]
    if not code:
        return line
    prefix = ""
    if line[code[0]][0] == "word" and len(code) == 2 and code[1] == code[0] + 1:
        prefix = "".join(c[1] for c in line[code[0]][1])
        code = code[1:]
    if len(code) != 1 or line[code[0]][0] != "string" or prefix not in STRING_PREFIXES:
        return line
    cells = line[code[0]][1]
    if any(c[0] != DATA or c[2] for c in cells):
        return line  # a Jinja tag in the string: what it renders is not ours to judge
    start = code[0] - (1 if prefix else 0)
    return line[:start] + [("string", EMPTY_STRING)] + line[code[0] + 1:]


def _without_trailing_ws(line):
    end = len(line) - (1 if line and line[-1][0] == "nl" else 0)
    while end > 0 and line[end - 1][0] == "ws" and not line[end - 1][1][0][2]:
        del line[end - 1]
        end -= 1
    return line


def _text(lines) -> str:
    return "".join(c[1] for line in lines for _, cells in line for c in cells)
