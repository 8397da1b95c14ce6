"""Where the project's data folders live.

slt is installed editable (``make setup``), so the top-level ``tables/`` and
``yade_templates/`` folders sit next to the package.  ``SLT_ROOT`` overrides
that for an installed copy.
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(os.environ.get("SLT_ROOT", Path(__file__).resolve().parent.parent))
TABLES = ROOT / "tables"
PAPER_TABLES = TABLES / "paper"
YADE_TABLES = TABLES / "yade"
PLANS = TABLES / "plans"
TEMPLATES = ROOT / "yade_templates"
EXAMPLES = ROOT / "examples"
