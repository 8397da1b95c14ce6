"""Coefficient tables (``tables/<set>/*.csv``) and the paper's way of reading them.

A table set is a folder of tidy CSV files, one row per table cell, sharing the columns
``table, coefficient, rmin_mm, ratio, strength_ratio, strength_ratio_lo, strength_ratio_hi, equation,
plan, value, r2, source`` (blank where a column does not apply; tables/README.md describes each file).
Files without a ``coefficient`` column (table 14, the sandstone case) are reference data, kept apart.

Reading a coefficient follows section 4 step 5 of the paper: the particle size ratio and strength
ratio are fixed (chosen from what the tables hold) and the value is interpolated linearly in Rmin
between the two nearest rows; no extrapolation.  Every value comes back with the cells it was read
from, so a calibration can say where each number came from.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

from .errors import TableError
from .paths import NAMES, table_set

KEY_COLUMNS = ("rmin_mm", "ratio", "strength_ratio", "strength_ratio_lo", "strength_ratio_hi")
REQUIRED_COLUMNS = ("table", "coefficient", "value")


@dataclass(frozen=True)
class Cell:
    """One table cell: a coefficient value at its keys (None where a key does not apply)."""

    table: str
    coefficient: str
    value: float
    rmin_mm: float | None = None
    ratio: float | None = None
    strength_ratio: float | None = None
    strength_ratio_lo: float | None = None
    strength_ratio_hi: float | None = None
    equation: str = ""
    plan: str = ""
    r2: float | None = None
    source: str = ""
    file: str = ""
    n_runs: int | None = None  # runs behind a fitted cell (slt fit)

    def as_dict(self) -> dict:
        keys = ("table", "coefficient", "value", "rmin_mm", "ratio", "strength_ratio",
                "strength_ratio_lo", "strength_ratio_hi", "equation", "plan", "r2", "source", "file")
        return {k: getattr(self, k) for k in keys if getattr(self, k) not in (None, "")}


@dataclass(frozen=True)
class Lookup:
    """A looked-up value, how it was obtained, and the cells it came from."""

    coefficient: str
    value: float
    method: str  # "exact" or "linear in Rmin"
    cells: tuple[Cell, ...]
    weights: tuple[float, ...]
    query: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {
            "coefficient": self.coefficient,
            "value": self.value,
            "method": self.method,
            "query": self.query,
            "cells": [dict(c.as_dict(), weight=w) for c, w in zip(self.cells, self.weights)],
        }


def _num(text: str | None, where: str) -> float | None:
    if text is None or text.strip() in ("", "—", "-"):
        return None
    try:
        return float(text)
    except ValueError:
        raise TableError(f"{where}: not a number: {text!r}") from None


def _same(a: float | None, b: float | None) -> bool:
    return a is not None and b is not None and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


def _fmt(x: float) -> str:
    return f"{x:g}"


class TableSet:
    """The cells of one table set (``paper``, ``yade`` or a folder), indexed by coefficient."""

    def __init__(self, name: str, folder: Path, cells: list[Cell], reference: list[dict]):
        self.name = name
        self.folder = folder
        self.cells = cells
        self.reference = reference  # rows of files without a coefficient column (table 14)
        self._by_coef: dict[str, list[Cell]] = {}
        for c in cells:
            self._by_coef.setdefault(c.coefficient, []).append(c)
        self._check_duplicates()

    # --- loading ---------------------------------------------------------------------------------
    @classmethod
    def load(cls, name_or_path: str | Path = "paper") -> "TableSet":
        text = str(name_or_path)
        folder = table_set(text)
        label = text if text in NAMES else str(folder)
        if not folder.is_dir():
            hint = " (run `slt fit SPEC` to make ./tables/yade)" if text == "yade" else ""
            raise TableError(f"table set {label!r}: no such folder {folder}{hint}; use 'paper', 'yade' or a folder")
        files = sorted(folder.glob("*.csv"))
        if not files:
            raise TableError(f"table set {label!r}: no *.csv files in {folder}")
        cells: list[Cell] = []
        reference: list[dict] = []
        for path in files:
            with path.open(newline="", encoding="utf-8") as fh:
                reader = csv.DictReader(fh)
                columns = reader.fieldnames or []
                if "coefficient" not in columns:
                    reference.extend(dict(row, file=path.name) for row in reader)
                    continue
                missing = [c for c in REQUIRED_COLUMNS if c not in columns]
                if missing:
                    raise TableError(f"{path}: missing column(s) {', '.join(missing)}")
                for lineno, row in enumerate(reader, start=2):
                    where = f"{path}:{lineno}"
                    value = _num(row.get("value"), where)
                    if value is None:
                        continue  # a missing cell is simply absent
                    cells.append(Cell(
                        table=str(row["table"]).strip(),
                        coefficient=row["coefficient"].strip(),
                        value=value,
                        **{k: _num(row.get(k), where) for k in KEY_COLUMNS},
                        equation=(row.get("equation") or "").strip(),
                        plan=(row.get("plan") or "").strip(),
                        r2=_num(row.get("r2"), where),
                        source=(row.get("source") or "").strip(),
                        file=path.name,
                    ))
        return cls(label, folder, cells, reference)

    def _check_duplicates(self) -> None:
        seen: dict[tuple, Cell] = {}
        for c in self.cells:
            key = (c.coefficient,) + tuple(getattr(c, k) for k in KEY_COLUMNS)
            if key in seen:
                raise TableError(
                    f"table set {self.name!r}: {c.coefficient} appears twice at the same keys "
                    f"({seen[key].file} and {c.file}); keep one"
                )
            seen[key] = c

    # --- queries ---------------------------------------------------------------------------------
    def coefficients(self) -> list[str]:
        return sorted(self._by_coef)

    def table_of(self, coefficient: str) -> str:
        cells = self._cells(coefficient)
        return ", ".join(sorted({c.table for c in cells}, key=lambda t: (len(t), t)))

    def _cells(self, coefficient: str) -> list[Cell]:
        cells = self._by_coef.get(coefficient)
        if not cells:
            raise TableError(
                f"table set {self.name!r} has no coefficient {coefficient!r} "
                f"(it has: {', '.join(self.coefficients())})"
            )
        return cells

    def lookup(self, coefficient: str, rmin: float | None = None, ratio: float | None = None,
               strength_ratio: float | None = None) -> Lookup:
        """The value of ``coefficient`` at Rmin (metres), Rmax/Rmin and tau_cs/sigma_cn.

        Keys a table does not have are ignored (K_B has no strength ratio); keys it has must be given.
        Raises TableError naming the table, the coefficient and what the table covers.
        """
        cells = self._cells(coefficient)
        label = f"table {self.table_of(coefficient)} ({self.name}): {coefficient}"
        rmin_mm = None if rmin is None else rmin * 1e3
        query = {"rmin_mm": rmin_mm, "ratio": ratio, "strength_ratio": strength_ratio}
        query = {k: v for k, v in query.items() if v is not None}
        at: list[str] = []

        # strength ratio: exact value, or a bin [lo, hi]
        if any(c.strength_ratio is not None or c.strength_ratio_lo is not None for c in cells):
            if strength_ratio is None:
                raise TableError(f"{label} depends on the strength ratio tau_cs/sigma_cn; give one")
            chosen = [c for c in cells if _same(c.strength_ratio, strength_ratio) or (
                c.strength_ratio is None and c.strength_ratio_lo is not None
                and c.strength_ratio_lo - 1e-9 <= strength_ratio <= c.strength_ratio_hi + 1e-9)]
            if not chosen:
                raise TableError(f"{label} has no strength ratio {_fmt(strength_ratio)}; available: "
                                 f"{_strength_ratios(cells)}")
            cells = chosen
            at.append(f"strength ratio {_fmt(strength_ratio)}")

        # particle size ratio: fixed, as in the paper (pick a ratio the table holds)
        if any(c.ratio is not None for c in cells):
            if ratio is None:
                raise TableError(f"{label} depends on Rmax/Rmin; give one")
            chosen = [c for c in cells if _same(c.ratio, ratio)]
            if not chosen:
                avail = ", ".join(_fmt(r) for r in sorted({c.ratio for c in cells if c.ratio is not None}))
                raise TableError(f"{label}{_at(at)} has no Rmax/Rmin = {_fmt(ratio)}; available: {avail}")
            cells = chosen
            at.append(f"Rmax/Rmin {_fmt(ratio)}")

        # Rmin: exact cell or linear between the nearest rows below and above
        if any(c.rmin_mm is not None for c in cells):
            if rmin_mm is None:
                raise TableError(f"{label} depends on Rmin; give one")
            rows = sorted((c for c in cells if c.rmin_mm is not None), key=lambda c: c.rmin_mm)
            exact = [c for c in rows if _same(c.rmin_mm, rmin_mm)]
            if exact:
                return Lookup(coefficient, exact[0].value, "exact", (exact[0],), (1.0,), query)
            below = [c for c in rows if c.rmin_mm < rmin_mm]
            above = [c for c in rows if c.rmin_mm > rmin_mm]
            if not below or not above:
                span = ", ".join(_fmt(c.rmin_mm) for c in rows)
                raise TableError(f"{label}{_at(at)}: Rmin {_fmt(rmin_mm)} mm is outside the table "
                                 f"(rows at Rmin {span} mm); choose Rmin within "
                                 f"{_fmt(rows[0].rmin_mm)}-{_fmt(rows[-1].rmin_mm)} mm")
            lo, hi = below[-1], above[0]
            w = (rmin_mm - lo.rmin_mm) / (hi.rmin_mm - lo.rmin_mm)
            value = lo.value + w * (hi.value - lo.value)
            return Lookup(coefficient, value, "linear in Rmin", (lo, hi), (1.0 - w, w), query)

        if len(cells) != 1:  # cannot happen after the duplicate check, but say so if it does
            raise TableError(f"{label}{_at(at)}: {len(cells)} cells match; the table is ambiguous")
        return Lookup(coefficient, cells[0].value, "exact", (cells[0],), (1.0,), query)

    def reference_rows(self, table: str | None = None) -> list[dict]:
        return [r for r in self.reference if table is None or str(r.get("table")) == str(table)]


def _at(parts: list[str]) -> str:
    return f" at {', '.join(parts)}" if parts else ""


def _strength_ratios(cells: list[Cell]) -> str:
    out = set()
    for c in cells:
        if c.strength_ratio is not None:
            out.add(_fmt(c.strength_ratio))
        elif c.strength_ratio_lo is not None:
            lo, hi = c.strength_ratio_lo, c.strength_ratio_hi
            out.add(_fmt(lo) if _same(lo, hi) else f"{_fmt(lo)}-{_fmt(hi)}")
    return ", ".join(sorted(out, key=lambda s: float(s.split("-")[0])))


def load(name_or_path: str | Path = "paper") -> TableSet:
    """Load a table set: ``paper`` (tables/paper), ``yade`` (tables/yade) or a folder path."""
    return TableSet.load(name_or_path)
