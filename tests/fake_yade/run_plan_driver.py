"""`slt ...` in a subprocess, with the fixture scene and a small plan from a JSON file.

Usage: FAKE_PLAN_FILE=plan.json python run_plan_driver.py run-plan T --out DIR ...
plan.json is a list of [plan, spec]; it replaces what definitions.expand would return.
"""

import json
import os
import signal
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from fake_yade import scene  # noqa: E402
from slt_cli.commands import run_plan  # noqa: E402

ITEMS = [(plan, spec) for plan, spec in json.loads(Path(os.environ["FAKE_PLAN_FILE"]).read_text())]
run_plan.expand_spec = lambda spec_str, profile, seed: list(ITEMS)
run_plan._consolidator = lambda: None  # the test plan is not one of tables/plans

# A shell's background job may start us with SIGINT ignored; the test sends SIGINT on purpose.
signal.signal(signal.SIGINT, signal.default_int_handler)

from slt_cli.cli import main  # noqa: E402

if __name__ == "__main__":  # a Dask worker spawned from this process imports it again
    main(sys.argv[1:], obj={"kinds": scene.KINDS})
