"""Progress bars with an ETA on stderr, shown only to a person at a terminal.

``shown(as_json)`` is the one rule: a bar appears when stderr is a terminal and the output is not
``--json`` (pipes, logs and CI stay clean).  ``runs_bar`` counts finished runs of a batch (tqdm's own
ETA from the rate); ``one_run`` shows a single run's elapsed time against its estimated cost
(``engine.costs``: measured median or guess, said in the bar), since a run reports nothing until it ends.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager


def shown(as_json: bool = False, stream=None) -> bool:
    stream = stream or sys.stderr
    return not as_json and hasattr(stream, "isatty") and stream.isatty()


def runs_bar(total: int, desc: str, enabled: bool):
    """A tqdm bar over runs (disabled: a no-op object with the same methods)."""
    from tqdm import tqdm
    return tqdm(total=total, file=sys.stderr, unit="run", desc=desc, dynamic_ncols=True,
                disable=not (enabled and total))


def distinct_runs(bar):
    """An executor ``on_result`` that advances ``bar`` once per distinct run key (a calibration hands
    a finished run to the executor again when it replicates a set on more seeds)."""
    seen = set()

    def on_result(outcome):
        key = outcome.result.key
        if key not in seen:
            seen.add(key)
            bar.update(1)
    return on_result


def echo(msg: str, enabled: bool) -> None:
    """A line on stderr that does not tear a bar shown at the terminal (``enabled``: one is shown)."""
    if enabled:
        from tqdm import tqdm
        tqdm.write(msg, file=sys.stderr)
    else:
        import click
        click.echo(msg, err=True)


@contextmanager
def one_run(desc: str, estimate: float, how: str, enabled: bool, tick: float = 0.5):
    """While the body runs, a bar of elapsed seconds over the estimate ("~53 s, measured")."""
    if not enabled:
        yield
        return
    from tqdm import tqdm
    total = max(1.0, float(estimate))
    bar = tqdm(total=total, file=sys.stderr, desc=f"{desc} (~{total:.0f} s, {how})", dynamic_ncols=True,
               bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed} elapsed, ETA {remaining}")
    done = threading.Event()
    start = time.monotonic()

    def advance():
        while not done.wait(tick):
            # past the estimate the bar waits at 99% rather than claim the run is over
            target = min(time.monotonic() - start, 0.99 * total)
            bar.update(max(0.0, target - bar.n))

    ticker = threading.Thread(target=advance, daemon=True)
    ticker.start()
    try:
        yield
        done.set()
        ticker.join()
        bar.update(total - bar.n)
    finally:
        done.set()
        ticker.join()
        bar.close()
