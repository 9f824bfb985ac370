"""One writer per results folder, whichever checkout or user starts it.

Snakemake's own lock lives in each checkout's ``.snakemake/``: two clones (two
users, or one user's two checkouts) pointed at one ``results`` folder, a
cluster's shared scratch say, would both write its samples and runs. This lock
lives in the results folder itself (``.pipeline.lock``): the Snakefile's
``onstart`` takes it before the first job, so a second sweep on the folder is
refused with who holds it (user, host, process, checkout, since when).

It is a POSIX record lock (``fcntl.lockf``), held by the Snakemake process for
its whole life: the kernel drops it when that process ends, however it ends
(``kill -9``, a crash, power loss), so a lock is never left behind. It also
works across the nodes of an NFS mount (NFSv4, or NFSv3 with lockd). The
holder's description is written into the file for the refusal's message; after a
crash the file stays with its old text but no lock, and the next sweep takes it.
"""
from __future__ import annotations

import datetime
import errno
import fcntl
import getpass
import json
import os
import socket
from pathlib import Path

__all__ = ["LOCK_NAME", "ResultsLocked", "acquire", "holder", "release"]

LOCK_NAME = ".pipeline.lock"

#: the lock files this process holds (their descriptors keep the locks)
_HELD: dict = {}


class ResultsLocked(RuntimeError):
    """Another sweep holds the results folder."""


def _describe(checkout: str) -> dict:
    try:
        user = getpass.getuser()
    except (KeyError, OSError):
        user = str(os.getuid())
    return {"user": user, "host": socket.gethostname(), "pid": os.getpid(), "checkout": checkout,
            "since": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")}


def _text(info: dict) -> str:
    return (f"{info.get('user', '?')}@{info.get('host', '?')} (process {info.get('pid', '?')}, "
            f"checkout {info.get('checkout', '?')}, since {info.get('since', '?')})")


def holder(results: str | Path) -> str | None:
    """Who holds the lock of ``results`` (a sentence), or None when nobody does."""
    path = Path(results) / LOCK_NAME
    if not path.exists():
        return None
    if os.path.realpath(path) in _HELD:
        # this process holds it; opening and closing the file here would drop a POSIX lock
        return _text(_read(_HELD[os.path.realpath(path)]))
    try:
        fd = os.open(path, os.O_RDWR)
    except OSError:
        return None
    try:
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno not in (errno.EACCES, errno.EAGAIN):
                raise
            return _text(_read(fd))
        fcntl.lockf(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)


def _read(fd: int) -> dict:
    os.lseek(fd, 0, os.SEEK_SET)
    raw = os.read(fd, 65536).decode("utf-8", "replace")
    try:
        info = json.loads(raw)
        return info if isinstance(info, dict) else {}
    except ValueError:
        return {}


def acquire(results: str | Path, checkout: str = "") -> Path:
    """Take the lock of the folder ``results`` (made if missing) for this process,
    or raise :class:`ResultsLocked` naming its holder. Taking it again in the
    holding process is a no-op. The lock ends with the process or :func:`release`."""
    folder = Path(results)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME
    key = os.path.realpath(path)
    if key in _HELD:
        return path
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o664)
    try:
        fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as e:
        info = _read(fd)
        os.close(fd)
        if e.errno in (errno.EACCES, errno.EAGAIN):
            raise ResultsLocked(
                f"results folder {folder} is in use by another sweep: {_text(info)}. "
                "Wait for it to end, or give this sweep its own folder (--config results=DIR); "
                "the lock ends with that process, so a crashed sweep never holds it") from None
        raise
    # the holder's description, for the next sweep's message (a stale text is harmless)
    os.ftruncate(fd, 0)
    os.lseek(fd, 0, os.SEEK_SET)
    os.write(fd, json.dumps(_describe(checkout), sort_keys=True).encode())
    os.fsync(fd)
    _HELD[key] = fd
    return path


def release(results: str | Path) -> None:
    """Drop this process's lock of ``results`` (nothing when it holds none)."""
    key = os.path.realpath(Path(results) / LOCK_NAME)
    fd = _HELD.pop(key, None)
    if fd is not None:
        fcntl.lockf(fd, fcntl.LOCK_UN)
        os.close(fd)
