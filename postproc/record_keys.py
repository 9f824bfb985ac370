"""A committed run record's key and the commit that made it.

A run whose committed record (``data/<study>/runs/<run>.json``) has the current
key is not run again; the key is a hash of what the run's result depends on.
Light on purpose (no numpy or pandas): the workflow computes every run's key
while it builds its DAG. :mod:`postproc.atlas_runs` re-exports these names.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

__all__ = ["RECORD_VERSION", "SCENE_ONLY_REDUCTION", "git_commit", "record_key", "committed_key"]

#: Bumped when a record's fields change meaning (old records are then stale).
RECORD_VERSION = 1


#: reduction options that only one scene reads: left out of the other scenes' keys
#: (a cannon's result does not depend on the slow drag's window)
SCENE_ONLY_REDUCTION = {"slow_drag_plateau": "slow_drag"}


def git_commit(cwd=None) -> str:
    """The checkout's commit (12 hex digits), '+dirty' when tracked files other than
    ``data/`` differ from it: the code that makes a record. ``data/`` is left out
    because the pipeline writes its records and products there as it goes (a
    sweep's first record would otherwise make every later one '+dirty')."""
    import subprocess
    try:
        head = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True, check=True, cwd=cwd).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":!data"],
                               capture_output=True, text=True, check=True, cwd=cwd).stdout.strip()
        return head + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def record_key(run: dict, sample: dict, reduction: dict) -> str:
    """Hash of what a run's result depends on: scene, overrides, the deposit
    sample's overrides and the reduction's options that apply to its scene
    (:data:`SCENE_ONLY_REDUCTION`) (16 hex digits)."""
    red = {k: v for k, v in (reduction or {}).items()
           if SCENE_ONLY_REDUCTION.get(k, run["scene"]) == run["scene"]}
    blob = {"version": RECORD_VERSION, "scene": run["scene"], "overrides": run["overrides"],
            "sample": sample["overrides"], "reduction": red}
    return hashlib.sha256(json.dumps(blob, sort_keys=True, default=float).encode()).hexdigest()[:16]


def committed_key(path) -> str | None:
    """The key of a committed record, or None (no record, or unreadable)."""
    p = Path(path)
    if not p.is_file():
        return None
    try:
        return json.loads(p.read_text()).get("key")
    except (ValueError, OSError):
        return None
