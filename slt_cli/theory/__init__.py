"""Section 1 of the paper: the representative unit's closed forms (``unit``), its linear solver
(``solver``) and table 2's failure modes (``modes``).  Pure functions; angles in degrees."""

from .modes import failure_modes, table2_strengths, unit_strength
from .solver import elastic_constants, solve_unit
from .unit import DEFAULT_RATIO, check_inputs, summary, table6, table6_rows

__all__ = ["DEFAULT_RATIO", "check_inputs", "elastic_constants", "failure_modes", "solve_unit",
           "summary", "table2_strengths", "table6", "table6_rows",
           "unit_strength"]
