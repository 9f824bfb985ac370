"""Running a scene: render its deck, run it with LIGGGHTS (or continue an
interrupted run from its restart files), then write the scene's after-run
records (the deposit's sample.yaml, the full flume's fill.yaml)."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import yaml

from ..params import merge
from ..render import deck_hash
from ..run import LiggghtsError, run_deck
from .registry import RESTARTABLE, check_params, render_scene, scene as scene_of


def run_scene(scene: str, params: dict, outdir, np: int = 1, timeout_s: float | None = None,
              resume: bool = True):
    """Render ``scene`` into ``outdir`` and run it there (decks.run.run_deck).

    The deposit also writes ``sample.yaml`` (thickness, solid fraction, ...);
    the full flume writes ``fill.yaml`` (grains and mass after the excess
    removal).  Returns the RunResult.

    Restarts: with ``output.restart_every_s > 0`` the flow phase of the cannon
    and the full flume writes ``restart/flow.{a,b}.restart`` alternately.  If
    ``resume`` and ``outdir`` holds such files from an interrupted run of the
    same deck (same sha256), the run continues from the newest readable one
    (``run N upto``), appending to force.csv (rows after the restart point are
    replaced); a changed deck starts afresh, and its ``dump/`` is emptied
    first (the reductions read every snapshot there).
    """
    outdir = Path(outdir)
    check_folder_free(outdir)
    old_hash = None
    if (outdir / "params.yaml").exists():
        old_hash = (yaml.safe_load((outdir / "params.yaml").read_text()) or {}).get("deck_sha256")
    restarts = sorted((outdir / "restart").glob("flow.*.restart"), key=lambda f: f.stat().st_mtime,
                      reverse=True) if (outdir / "restart").is_dir() else []
    # LIGGGHTS 3.8 reading a restart file cut short (a kill while it was written)
    # spins for ever instead of failing: such a file is dropped, never read
    whole, torn = split_restarts([(f, f.stat().st_mtime_ns) for f in restarts],
                                 last_output_mtime_ns(outdir))
    for f in torn:
        f.unlink()
    restarts = whole
    deck = render_scene(scene, params, outdir)
    check_free_space(scene, params, outdir)
    new_hash = deck_hash(deck.read_text())
    res = None
    if resume and restarts and scene in RESTARTABLE and old_hash == new_hash:
        # a kill or a full disk may have cut the last row: the resumed run appends after it
        # (not even its header whole: start afresh)
        usable = restarts if trim_force_rows(outdir / "force.csv") else []
        for rf in usable:                         # the newest first; a torn file: the other
            # named from the run folder, where LIGGGHTS runs
            rdeck = render_scene(scene, merge(params, {"resume_from": os.path.relpath(rf, outdir)}),
                                 outdir)
            try:
                res = run_deck(rdeck.read_text(), outdir, np=np, timeout_s=timeout_s,
                               deck_name="in.resume.deck")
                if not join_resumed_force_rows(outdir / "force.csv"):
                    # rows lost before the restart point: the series would have a hole
                    res = None
                    break
                (outdir / "resumed_from.txt").write_text(f"{rf.name}\n")
                break
            except LiggghtsError as exc:
                if "restart" not in str(exc).lower() and rf is usable[-1]:
                    raise
                res = None
        # neither restart file readable: start again below
    if res is None:
        for f in restarts:
            f.unlink()
        (outdir / "resumed_from.txt").unlink(missing_ok=True)
        # a fresh run: an earlier deck's snapshots would be read as this run's
        for f in (outdir / "dump").glob("*"):
            if f.is_file():
                f.unlink()
        res = run_deck(deck.read_text(), outdir, np=np, timeout_s=timeout_s)
    check_disk_not_full(outdir)
    after = scene_of(scene).after_run
    if after is not None:
        after(check_params(scene, params, outdir), outdir)
    return res


class RunFolderBusyError(RuntimeError):
    """Processes of an earlier run still work in the run folder."""


def check_folder_free(outdir: Path, wait_s: float = 60.0) -> None:
    """Wait (up to ``wait_s``) until no process works in ``outdir`` any more,
    else refuse: ranks that outlived a killed mpirun go on writing force.csv
    and the restart files, over what this run would read and append. They
    stop by themselves within seconds, once they miss mpirun."""
    from ..procs import running_in, wait_gone
    left = wait_gone(running_in(outdir), wait_s) if outdir.is_dir() else []
    if left:
        raise RunFolderBusyError(
            f"{outdir}: processes {', '.join(map(str, left))} still run there after {wait_s:.0f} s "
            "(an earlier run of this folder, e.g. MPI ranks that outlived a killed mpirun); stop "
            "them (kill PID) and run the same command again: finished rows and restart files are kept")


class DiskSpaceError(RuntimeError):
    """Too little free space for what a run writes (refused before it starts), or a
    run that filled its disk (failed at its end, its folder kept to resume)."""


#: the environment switch that skips :func:`check_free_space` (the fault cases
#: fill a disk during a run with it; never set for real work)
SKIP_SPACE_CHECK_ENV = "GRANULAR_SKIP_FREE_SPACE_CHECK"

#: a run that ends with less free space than this on its disk may have been cut short
FULL_DISK_BYTES = 1 << 20


def check_free_space(scene: str, params: dict, outdir: Path) -> None:
    """Refuse a run whose output (an upper bound: decks.run_size.output_bytes,
    less what its folder already holds) does not fit on its disk, before it
    starts: a disk that fills mid-run loses the run's log (on that disk) and
    can cost the force rows a restart would need."""
    import shutil

    from ..run_size import output_bytes
    if os.environ.get(SKIP_SPACE_CHECK_ENV) == "1":
        print(f"run_scene: {SKIP_SPACE_CHECK_ENV}=1: the free-space check is off (fault injection)")
        return
    try:
        need = output_bytes(scene, params)
    except (ValueError, KeyError):
        return                        # no size model for this parameter set: nothing to check
    have = sum(f.stat().st_size for f in Path(outdir).rglob("*") if f.is_file())
    free = shutil.disk_usage(outdir).free
    if need - have > free:
        raise DiskSpaceError(f"No space left on device for this run: it writes at most about "
                             f"{need / 1e6:.0f} MB, {free / 1e6:.1f} MB are free on the disk of {outdir}; "
                             "free some space (or give the results another disk) and run the same command "
                             "again: finished runs are kept")


def check_disk_not_full(outdir: Path) -> None:
    """Fail a run that ended on a full disk: LIGGGHTS 3.8 does not check its
    writes, so a dump or force row written into a full disk is lost while the
    run exits 0. The run folder (restart files, rows written before) is kept, so
    the same command resumes it once there is room."""
    import shutil
    free = shutil.disk_usage(outdir).free
    if free < FULL_DISK_BYTES:
        raise DiskSpaceError(f"No space left on device: the disk of {outdir} filled while the run wrote "
                             f"({free} bytes free at its end), so its dumps or force rows may be cut short; "
                             "free some space and run the same command again (the run resumes from its "
                             "restart files, or starts afresh)")


def last_output_mtime_ns(outdir: Path) -> int | None:
    """When the run last wrote its force series or log (rank 0 flushes both
    after each output step); None if neither is there."""
    times = [f.stat().st_mtime_ns for f in (outdir / "force.csv", outdir / "log.liggghts") if f.exists()]
    return max(times) if times else None


def split_restarts(restarts: list, last_output_ns: int | None) -> tuple[list, list]:
    """``(file, mtime_ns)`` pairs, newest first -> (whole, torn) files.

    The restart of step S is written (by rank 0, whole) before the force row
    or thermo line of any later step, so a restart file modified after the
    run's last output is one the run was killed while writing. One written
    just before the kill, with no output after it, is taken for torn too: the
    run then continues from the other file, or starts afresh -- slower, never
    wrong."""
    if last_output_ns is None:
        return [], [f for f, _ in restarts]
    whole = [f for f, t in restarts if t < last_output_ns]
    return whole, [f for f, t in restarts if t >= last_output_ns]


def whole_rows(text: str) -> str:
    """``text`` of a CSV force series up to its first row that is not whole
    (cut short, no end of line, a field too many or too few, not a number):
    what a kill or a full disk left, before a resumed run appends to it."""
    lines = text.splitlines(keepends=True)
    if not lines or not lines[0].endswith("\n"):
        return ""
    n = len(lines[0].split(","))
    keep = [lines[0]]
    for line in lines[1:]:
        fields = line.rstrip("\n").split(",")
        if not line.endswith("\n") or len(fields) != n:
            break
        try:
            [float(f) for f in fields]
        except ValueError:
            break
        keep.append(line)
    return "".join(keep)


def trim_force_rows(path: Path) -> bool:
    """Cut ``path`` (force.csv) back to its whole rows (:func:`whole_rows`);
    the rows dropped lie after the restart point, so the resumed run writes
    them again. False when not even its header is whole (or it is absent)."""
    if not path.exists():
        return False
    text = path.read_text(errors="replace")
    whole = whole_rows(text)
    if whole != text:
        path.write_text(whole)
    return bool(whole)


def join_resumed_force_rows(path: Path) -> bool:
    """After a resumed run appended to force.csv (its own header line first):
    the old rows up to the first appended one, then the appended rows, one
    header. False, file untouched, when the two parts leave a gap (the old
    rows end more than 1.5 output intervals before the restart point: rows
    lost, e.g. a full disk that took the force rows but not the restart
    file): the run must then start afresh."""
    lines = [l for l in path.read_text().splitlines() if l]
    heads = [i for i, l in enumerate(lines) if l.startswith("time_s")]
    if len(heads) < 2:
        return True                               # nothing appended, or no header to split at
    cut = heads[-1]
    old = [l for l in lines[1:cut] if not l.startswith("time_s")]
    new = lines[cut + 1:]
    if not new:
        return True
    t_old = [float(r.split(",", 1)[0]) for r in old]
    t0 = float(new[0].split(",", 1)[0])
    keep = [r for r, t in zip(old, t_old) if t < t0]
    if len(keep) >= 2:
        step = float(np.median(np.diff([float(r.split(",", 1)[0]) for r in keep])))
        if t0 - float(keep[-1].split(",", 1)[0]) > 1.5 * step:
            return False
    elif old:
        return False                              # the restart lies past every old row
    path.write_text("\n".join([lines[0], *keep, *new]) + "\n")
    return True

