"""An exclusive flock around heavy runs and timings, so runs of several
engineers (or jobs) on one machine serialize instead of polluting timings.

Shared by the validation runs (pipeline.validation.runner) and the cannon
benchmark (workflow/scripts/bench_cannon.py); it is run execution, and
belongs beside decks.run once the decks package is split by concern."""
from __future__ import annotations

import contextlib
import fcntl


@contextlib.contextmanager
def cpu_lock(path):
    """Hold an exclusive flock on ``path`` (None or "": no lock)."""
    if not path:
        yield
        return
    with open(path, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
