"""A run's process tree, and killing all of it.

Open MPI's ``mpirun`` puts each rank in a process group of its own, so a
signal to mpirun's group leaves the ranks running: rank 0 then goes on
writing force.csv after mpirun is gone, over what a resumed run appends.
Whoever stops a run stops its whole tree, and waits until it is gone.
"""
from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def _pids() -> list:
    """The pids listed in /proc (none where there is no /proc: no process
    tree to walk, only the launched process itself is then killed)."""
    try:
        return [d for d in os.listdir("/proc") if d.isdigit()]
    except OSError:
        return []


def _ppids() -> dict:
    out = {}
    for d in _pids():
        try:
            stat = Path(f"/proc/{d}/stat").read_text()
        except OSError:
            continue
        # the command name is in parentheses and may hold spaces: split after it
        fields = stat[stat.rindex(")") + 2:].split()
        out[int(d)] = int(fields[1])
    return out


def descendants(pid: int) -> list:
    """Every process below ``pid`` (children, their children, ...), from /proc."""
    children = {}
    for p, pp in _ppids().items():
        children.setdefault(pp, []).append(p)
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def kill_tree(pid: int) -> list:
    """SIGKILL ``pid`` and everything below it, as a power loss would: the tree
    is stopped first (a stopped process starts no new child), collected again
    until it no longer grows, then killed, each process and each process group
    it leads (mpirun's ranks sit in groups of their own). Only this tree's
    processes are touched. Returns the pids killed."""
    seen: set = set()
    for _ in range(5):
        tree = [pid] + descendants(pid)
        new = [p for p in tree if p not in seen]
        if not new:
            break
        for p in new:
            try:
                os.kill(p, signal.SIGSTOP)
            except ProcessLookupError:
                pass
        seen.update(new)
    groups = set()
    for p in seen:
        try:
            if os.getpgid(p) == p:
                groups.add(p)
        except ProcessLookupError:
            pass
    for p in seen:
        try:
            os.kill(p, signal.SIGKILL)
        except ProcessLookupError:
            pass
    for g in groups:
        try:
            os.killpg(g, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return sorted(seen)


def alive(pid: int) -> bool:
    """``pid`` exists and is not a zombie (a zombie writes nothing more)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2:].split()[0] != "Z"


def wait_gone(pids, timeout_s: float = 30.0) -> list:
    """Wait until none of ``pids`` is alive (:func:`alive`); returns those
    still alive when ``timeout_s`` is up (none, normally: SIGKILL is not
    refused)."""
    t_end = time.time() + timeout_s
    left = [p for p in pids if alive(p)]
    while left and time.time() < t_end:
        time.sleep(0.05)
        left = [p for p in left if alive(p)]
    return left


def running_in(folder) -> list:
    """The live processes (not this one) whose working folder is ``folder``:
    LIGGGHTS ranks run in their run folder, so these are a run still going
    there, e.g. ranks that outlived a killed mpirun."""
    target = os.path.realpath(folder)
    out = []
    for d in _pids():
        if int(d) != os.getpid():
            try:
                cwd = os.readlink(f"/proc/{d}/cwd")
            except OSError:
                continue
            if cwd == target and alive(int(d)):
                out.append(int(d))
    return sorted(out)


#: the names a LIGGGHTS rank runs under (argv[0]'s file name): the Debian binary, LAMMPS'
LIGGGHTS_NAMES = ("liggghts", "lmp", "lmp_mpi", "lmp_serial")


def ranks_in(folder) -> list:
    """:func:`running_in` ``folder`` that are LIGGGHTS ranks (by argv[0]), not, say, a
    shell someone opened there."""
    out = []
    for p in running_in(folder):
        try:
            argv0 = Path(f"/proc/{p}/cmdline").read_bytes().split(b"\0")[0].decode(errors="replace")
        except OSError:
            continue
        if os.path.basename(argv0) in LIGGGHTS_NAMES:
            out.append(p)
    return out


#: s a failed run's surviving ranks get to end by themselves before they are killed
RANK_GRACE_S = 10.0


def reap_ranks(folder, grace_s: float | None = None) -> list:
    """After a failed mpirun (a rank crashed: mpirun ends the others, which can take a
    moment, or it died itself): the ranks still running in ``folder`` after ``grace_s``
    (:data:`RANK_GRACE_S`) are killed, and waited for, so none writes on after the run
    is reported failed. Returns the pids it had to kill."""
    left = wait_gone(ranks_in(folder), RANK_GRACE_S if grace_s is None else grace_s)
    for p in left:
        try:
            os.kill(p, signal.SIGKILL)
        except ProcessLookupError:
            pass
    wait_gone(left, 10.0)
    return left
