"""A committed run record's key and the commit that made it.

A run whose committed record (``data/<study>/runs/<run>.json``) has the current
key is not run again; the key is a hash of what the run's result depends on.
Light on purpose (no numpy or pandas): the workflow computes every run's key
while it builds its DAG. :mod:`pipeline.atlas_runs` re-exports these names.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

__all__ = ["RECORD_VERSION", "REDUCTION_VERSION", "SCENE_ONLY_REDUCTION", "PLUGIN_FILES", "SHARED_FILES",
           "code_files", "code_fingerprint", "StaleRunError", "check_run_code",
           "git_commit", "record_key", "committed_key"]

#: Bumped when a record's fields change meaning (old records are then stale).
RECORD_VERSION = 1

#: Bumped when the reduction's code changes a figure of a run's summary (the
#: dumps -> summary.json step: plateau, Fr, Cd, Phi, ...). tests/test_postproc_run.py
#: (and the slow drag's test_postproc_slow_drag.py) pin synthetic reductions to this number, so a changed figure fails
#: there until the version (and with it every record key) is bumped; the shear box's reduction
#: (postproc.shear_test) likewise, in tests/test_shear_box.py.
REDUCTION_VERSION = 1

#: What, beside a run's parameters, makes its numbers: the contact plugin's source,
#: the scenes' defaults, the deposit's and the shared deck template, and the run's
#: own scene template and defaults file (decks/scene_defaults/, scenes added later) (:func:`code_files`; globs under the checkout). The deck
#: renderers' Python is pinned by the rendered decks' hashes (tests/test_decks_unchanged.py).
PLUGIN_FILES = ("contact_models/*.h", "contact_models/*.cpp", "contact_models/VERSION")
SHARED_FILES = ("decks/defaults.yaml", "decks/templates/scene_common.j2", "decks/templates/deposit.j2")

#: reduction options that only one scene reads: left out of the other scenes' keys
#: (a cannon's result does not depend on the slow drag's window)
SCENE_ONLY_REDUCTION = {"slow_drag_plateau": "slow_drag"}

_ROOT = Path(__file__).resolve().parents[1]
_FINGERPRINTS: dict = {}


def code_files(scene: str) -> tuple:
    """The globs of the code a ``scene`` run's numbers depend on: a new scene's
    template, or another scene's, leaves its records as they are."""
    if not scene or "/" in scene or scene.startswith("."):
        raise ValueError(f"scene {scene!r}: not a scene name")
    return PLUGIN_FILES + SHARED_FILES + (f"decks/templates/{scene}.j2", f"decks/scene_defaults/{scene}.yaml")


def code_fingerprint(scene: str, root=None) -> str:
    """Hash (16 hex digits) of :func:`code_files` of ``scene`` under ``root``
    (the checkout) and :data:`REDUCTION_VERSION`: a record made by other code
    has another key. Computed once per (scene, root) and process (the DAG asks
    for it for every run)."""
    root = Path(root) if root is not None else _ROOT
    if (scene, root) not in _FINGERPRINTS:
        h = hashlib.sha256(f"reduction {REDUCTION_VERSION}\n".encode())
        globs = code_files(scene)
        files = sorted({f for g in globs for f in root.glob(g) if f.is_file()})
        if not (root / "decks" / "templates" / f"{scene}.j2").is_file():        # then files holds it
            raise FileNotFoundError(f"{root}: no decks/templates/{scene}.j2 among {', '.join(globs)} "
                                    "(not a checkout of the project, or not a scene)")
        for f in files:
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
        _FINGERPRINTS[(scene, root)] = h.hexdigest()[:16]
    return _FINGERPRINTS[(scene, root)]


class StaleRunError(ValueError):
    """A finished run (or deposit) folder made by other code than the checkout's:
    its numbers are not those the record's key names."""


def check_run_code(provenance: dict, scene: str, where: str) -> str:
    """The code fingerprint a run folder's ``provenance`` (provenance.json, written by
    workflow/scripts/run_scene.py when it ran) says made it, checked against the
    checkout's for ``scene``; :class:`StaleRunError` naming ``where`` when it differs
    or is not there (a folder made before runs kept it). A record must never name
    today's key over a run of other code (the plugin, a template, the scenes'
    defaults), which a results folder kept across a change would otherwise give."""
    made = provenance.get("code_fingerprint")
    now = code_fingerprint(scene)
    if made != now:
        what = ("keeps no code fingerprint (made before runs kept one)" if made is None else
                f"was made by other code (fingerprint {made}, the checkout's {now}: the contact plugin, "
                "a deck template or the scenes' defaults changed since)")
        raise StaleRunError(f"{where} {what}: its numbers are not this code's; run it again "
                            "(snakemake ... --forcerun scene_run, or remove the folder)")
    return made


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


def record_key(run: dict, sample: dict, reduction: dict, code: str | None = None) -> str:
    """Hash of what a run's result depends on: scene, overrides, the deposit
    sample's overrides, the reduction's options that apply to its scene
    (:data:`SCENE_ONLY_REDUCTION`) and the code that makes the numbers
    (``code``, default :func:`code_fingerprint` of its scene) (16 hex digits)."""
    red = {k: v for k, v in (reduction or {}).items()
           if SCENE_ONLY_REDUCTION.get(k, run["scene"]) == run["scene"]}
    blob = {"version": RECORD_VERSION, "scene": run["scene"], "overrides": run["overrides"],
            "sample": sample["overrides"], "reduction": red,
            "code": code if code is not None else code_fingerprint(run["scene"])}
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
