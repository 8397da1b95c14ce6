"""Calibration: the analytic steps of section 4 (``analytic.calibrate_analytic``) and the simulation check.

``calibrate(inp, tables, verify=None)`` is the one entry point the CLI uses.  The analytic result is the
starting point; a ``verify`` callable takes the input and the analytic result and returns its own result:
``verify.verify`` simulates the candidate sets and moves every lever by the solver of ``solver.py`` (the command's
default mode); ``markdown.py`` and ``figure.py`` write its report.
"""

from __future__ import annotations

from typing import Callable

from ..inputs import CalibrationInput
from ..lookup import TableSet
from .analytic import AnalyticResult, calibrate_analytic

__all__ = ["AnalyticResult", "calibrate", "calibrate_analytic"]


def calibrate(inp: CalibrationInput, tables: TableSet,
              verify: Callable[[CalibrationInput, AnalyticResult], object] | None = None):
    start = calibrate_analytic(inp, tables)
    return start if verify is None else verify(inp, start)
