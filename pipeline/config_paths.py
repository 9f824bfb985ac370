"""The folders a config names, checked before any job starts.

An empty ``results`` sends the samples and runs to the filesystem's root (the
rules write ``{results}/samples/...``); a control character in a path makes
a file name no tool can show; a single quote or a backslash does not survive
Snakemake's own command line of a cluster job (``--config`` values quoted with
Python's ``repr``: with a ``'`` inside, in double quotes, where a shell expands
``$(...)``); an unwritable folder passes the dry run and fails the first job. :func:`check_output_dirs` refuses each of these at the dry run,
naming the key. It creates nothing: the folder, or its nearest existing parent,
must be a writable folder.
"""
from __future__ import annotations

import os
from pathlib import Path

from pipeline.config_errors import ConfigError

__all__ = ["path_problems", "check_output_dirs"]


def path_problems(key: str, value, writable: bool = True) -> list[str]:
    """What is wrong with the folder ``value`` of config key ``key`` (empty when nothing)."""
    if not isinstance(value, str) or not value.strip():
        return [f"{key} = {value!r}: an empty path (the pipeline would write from the filesystem's "
                "root): give a folder, e.g. results"]
    out = []
    bad = sorted({c for c in value if ord(c) < 32 or ord(c) == 127})
    if bad:
        out.append(f"{key} = {value!r}: a control character ({', '.join(repr(c) for c in bad)}) in a path")
    quotes = sorted({c for c in value if c in "'\\"})
    if quotes:
        # Snakemake's cluster executors pass --config values to each job through Python's
        # repr: with a ' in it, repr switches to double quotes, in which a shell runs $(...)
        # and `...`; a backslash comes back doubled (snakemake-interface-executor-plugins)
        out.append(f"{key} = {value!r}: a {' or '.join(repr(c) for c in quotes)} in a path, which a cluster "
                   "job's command line (Snakemake's --config, quoted by repr) cannot carry unchanged or "
                   "safely: rename the folder")
    if value != value.strip():
        out.append(f"{key} = {value!r}: leading or trailing blanks in a path")
    if os.path.abspath(value) == os.path.abspath(os.sep):
        out.append(f"{key} = {value!r}: the filesystem's root, not a folder of this workflow")
    if out or not writable:
        return out
    p = Path(os.path.abspath(value))
    anc = p
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        out.append(f"{key} = {value!r}: {anc} is a file, not a folder")
    elif not os.access(anc, os.W_OK | os.X_OK):
        what = "" if anc == p else f" (its nearest existing parent {anc})"
        out.append(f"{key} = {value!r}: not writable by this user{what}")
    return out


def check_output_dirs(dirs: dict, where: str = "config", writable: bool = True) -> None:
    """Refuse (:class:`ConfigError`) when any of ``{key: folder}`` is not a folder
    name (empty, control characters, the root) or, with ``writable``, not writable."""
    problems = [p for key, value in dirs.items() for p in path_problems(key, value, writable)]
    if problems:
        raise ConfigError(where, problems)
