"""One streaming loop over a run's dump snapshots, shared by every reduction that walks dumps.

In the spirit of MDAnalysis' analysis classes: a :class:`SnapshotSeries` is a
run's dump files over a time window; :func:`run_analyses` walks it once and
feeds each snapshot to one or several analysis objects, each with

* ``prepare()``: reset its accumulators;
* ``frame(t_s, snap)``: take one snapshot (``t_s`` its time in s);
* ``conclude()``: return its result.

An analysis declares the dump columns it needs in ``required`` (the loop asks
the reader for their union) and holds at most what it accumulates: the loop
keeps one snapshot in memory at a time. :class:`FrameRows` turns a pure
per-frame function into an analysis (one row per snapshot).

What the loop does, once for all its callers (postproc.run, postproc.history,
postproc.views, postproc.validation.reductions):

* file discovery: :func:`dump_series` (``RUN_DIR/dump/STEM.*.txt[.gz]`` in
  timestep order, :func:`postproc.dumpio.find_dump_files`);
* the time window ``[t0_s, t1_s]`` with its 1 ns guard (:data:`GUARD_S`:
  ``step * timestep`` round-off must not drop a snapshot at an edge); a
  per-step file whose ``step * timestep`` lies outside the window is not
  opened (that file test has no guard: the rule the reductions always had);
* the timestep conversion: ``Snapshot.time_s(timestep_s)``, ``ITEM: TIME``
  when the dump has it (a series built with ``timed=False``, for reductions
  that only pool snapshots, gives ``t_s = None`` where the dump has neither);
* required columns, checked by the reader on every snapshot.

Replay (one read of each file per reduction): a reduction that needs two
passes, the second depending on the first's result (postproc.run's transit
lags), can keep a small per-snapshot *frame* (``to_frame(t_s, snap)``, e.g.
the grains of the measurement strip) of each file the first pass read whole
(``keep=``), and give them back to the second pass (``replay=``), which then
does not reopen those files. Frames are yielded in the series' file order,
replayed or fresh, so the analyses see the same snapshots in the same order
as from disk.
"""
from __future__ import annotations

import math
import os
import re
from typing import Callable, Iterable, Iterator, Optional, Sequence

from .dumpio import find_dump_files, iter_dump

__all__ = ["GUARD_S", "Analysis", "FrameRows", "SnapshotSeries", "dump_series", "file_step", "grains_lost",
           "in_window", "run_analyses"]

#: Guard (s) on a snapshot's time at the window's edges: ``step * timestep``
#: round-off (about 1e-15 s) must not drop a snapshot at an edge; 1 ns is far
#: below any dump interval (>= 1 ms).
GUARD_S = 1e-9


def file_step(path) -> Optional[int]:
    """The timestep a per-step dump file's name gives (its last integer), or None."""
    m = re.findall(r"\d+", os.path.basename(os.fspath(path)).replace(".gz", ""))
    return int(m[-1]) if m else None


def in_window(t_s: float, t0_s: float, t1_s: float) -> bool:
    """Whether time ``t_s`` lies in ``[t0_s, t1_s]``, with the :data:`GUARD_S` guard."""
    return t0_s - GUARD_S <= t_s <= t1_s + GUARD_S


def dump_series(run_dir, stem: str = "particles") -> list:
    """The dump files ``RUN_DIR/dump/STEM.*`` of a run, in timestep order."""
    return find_dump_files(os.path.join(os.fspath(run_dir), "dump"), stem)


class Analysis:
    """Base of the analyses fed by :func:`run_analyses` (see module doc)."""

    #: dump columns every snapshot must have for this analysis
    required: Sequence[str] = ()

    def prepare(self) -> None:
        pass

    def frame(self, t_s: float, snap) -> None:
        raise NotImplementedError

    def conclude(self):
        return None


class FrameRows(Analysis):
    """A pure per-frame function ``fn(t_s, snap) -> row`` as an analysis: its
    result is the list of ``(t_s, row)``, one per snapshot, in loop order."""

    def __init__(self, fn: Callable, required: Sequence[str] = ()):
        self.fn = fn
        self.required = tuple(required)

    def prepare(self) -> None:
        self.rows = []

    def frame(self, t_s: float, snap) -> None:
        self.rows.append((t_s, self.fn(t_s, snap)))

    def conclude(self) -> list:
        return self.rows


class SnapshotSeries:
    """A dump series over a time window, streamed one snapshot at a time.

    ``files`` in the order to walk (:func:`dump_series`); ``[t0_s, t1_s]``
    the window (the whole run by default); ``timestep_s`` the time step, for
    the dumps with no ``ITEM: TIME`` and for skipping per-step files outside
    the window; ``required`` the columns every snapshot must have;
    ``timed=False`` (whole run only): a snapshot whose time cannot be known
    (no ``ITEM: TIME``, no ``timestep_s``) gets ``t_s = None`` instead of an error.
    After a walk, ``files_opened`` lists the files read and ``whole_files``
    those of which every snapshot fell in the window.
    """

    def __init__(self, files: Iterable, t0_s: float = -math.inf, t1_s: float = math.inf,
                 timestep_s: Optional[float] = None, required: Sequence[str] = (),
                 timed: bool = True):
        if not timed and not (math.isinf(t0_s) and math.isinf(t1_s)):
            raise ValueError("an untimed series has no time window")
        self.timed = timed
        self.files = [os.fspath(f) for f in files]
        self.t0_s, self.t1_s = float(t0_s), float(t1_s)
        self.timestep_s = timestep_s
        self.required = tuple(required)
        self.files_opened: list = []
        self.whole_files: set = set()

    def _may_hold_window(self, path: str) -> bool:
        """False for a per-step file whose step time is outside the window (not
        opened); a single file may hold every snapshot, so it is always read."""
        step = file_step(path)
        if len(self.files) == 1 or step is None or self.timestep_s is None:
            return True
        t = step * self.timestep_s
        return self.t0_s <= t <= self.t1_s

    def _time_s(self, snap) -> Optional[float]:
        """The snapshot's time (s); None in an untimed series that cannot know it."""
        if not self.timed and snap.time is None and self.timestep_s is None:
            return None
        return snap.time_s(self.timestep_s)

    def walk(self, replay: Optional[dict] = None) -> Iterator[tuple]:
        """Yield ``(path, t_s, item, fresh)``: a snapshot read from ``path``
        (``fresh``) or, for a path in ``replay``, its kept frames (not reopened)."""
        replay = replay or {}
        for path in self.files:
            if not self._may_hold_window(path):
                continue
            if path in replay:
                for t_s, frame in replay[path]:
                    if t_s is None or in_window(t_s, self.t0_s, self.t1_s):
                        yield path, t_s, frame, False
                continue
            self.files_opened.append(path)
            whole = True
            for snap in iter_dump(path, required=self.required):
                t_s = self._time_s(snap)
                if t_s is None or in_window(t_s, self.t0_s, self.t1_s):
                    yield path, t_s, snap, True
                else:
                    whole = False
            if whole:
                self.whole_files.add(path)

    def __iter__(self) -> Iterator[tuple]:
        """``(t_s, snap)`` of every snapshot in the window."""
        for _, t_s, snap, _ in self.walk():
            yield t_s, snap


def run_analyses(series: SnapshotSeries, analyses: Sequence, to_frame: Optional[Callable] = None,
                 keep: Optional[dict] = None, replay: Optional[dict] = None,
                 keep_max_bytes: float = math.inf) -> list:
    """Walk ``series`` once and feed every snapshot to each of ``analyses``.

    ``prepare()`` of each, then ``frame(t_s, x)`` of each per snapshot (in
    the order given), then the list of their ``conclude()``. ``x`` is the
    snapshot, or ``to_frame(t_s, snap)`` when given (a reduced frame, made once
    for all the analyses). ``keep``: a dict that receives, per file read whole,
    its ``[(t_s, frame)]``; ``replay``: such a dict from an earlier pass, whose
    files are not reopened (see module doc); ``keep_max_bytes`` bounds the
    frames kept (their ``nbytes``): past it, the later files are not kept, and
    the next pass reads them again. The required columns are the series' and
    the analyses' together.
    """
    need = list(series.required)
    for a in analyses:
        need += [c for c in getattr(a, "required", ()) if c not in need]
    series.required = tuple(need)
    for a in analyses:
        a.prepare()
    kept: dict = {}
    kept_bytes = 0.0
    for path, t_s, item, fresh in series.walk(replay):
        x = to_frame(t_s, item) if (fresh and to_frame is not None) else item
        if keep is not None and fresh:
            kept_bytes += getattr(x, "nbytes", 0)
            if kept_bytes <= keep_max_bytes:
                kept.setdefault(path, []).append((t_s, x))
            else:
                kept.pop(path, None)       # a file is replayed whole or not at all
        for a in analyses:
            a.frame(t_s, x)
    if keep is not None:
        keep.update({p: frames for p, frames in kept.items() if p in series.whole_files})
    return [a.conclude() for a in analyses]


def grains_lost(run_dir) -> Optional[int]:
    """Grains in a run's first particle dump minus those in its last (None without dumps):
    in a closed mould, the grains that left the box."""
    files = dump_series(run_dir)
    if not files:
        return None
    first = next(iter(iter_dump(files[0])))
    last = first
    for last in iter_dump(files[-1]):
        pass
    return int(len(first.data) - len(last.data))
