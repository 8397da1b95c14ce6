"""Calibration: section 4's analytic steps (``analytic.calibrate_analytic``), then the simulated loop
(``verify.verify``) from that start, which moves every lever by the solver of ``solver.py``; ``summary.py``
builds the report object, ``markdown.py`` and ``figure.py`` write its report.  ``slt calibrate`` calls the
two steps in turn (``commands/calibrate.py``)."""
