"""Is a finished run's output whole?  Checked before it is reduced into a table.

The dump and force readers skip a cut-short last snapshot or line with a
warning (:class:`~postproc.errors.TruncatedSnapshotWarning`): right for a
run being read while it runs, or killed. A run whose ``provenance.json`` is
written has finished, so a cut-short file there is damage (a full disk, a
copy cut short, a file overwritten), and a table must not be built from it.
:func:`strict_files` turns those warnings into :class:`IncompleteRunError`
naming the file; :func:`check_run_files` checks what no single file shows:
a force series that stops before the run's end, a dump series with a
snapshot missing or empty.
"""
from __future__ import annotations

import os
import re
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Optional, Sequence

from .errors import PostprocError, TruncatedSnapshotWarning

__all__ = ["IncompleteRunError", "strict_files", "force_coverage_problem", "dump_series_problems",
           "check_run_files"]

#: what to do about a damaged finished run
REDO = "rerun the run (remove its provenance.json, then run the sweep again)"


class IncompleteRunError(PostprocError):
    """A finished run's file is cut short or missing: the run is refused."""


@contextmanager
def strict_files(what: str) -> Iterator[None]:
    """Inside the block, a cut-short snapshot or line of any file read is an
    :class:`IncompleteRunError` (``what``: the run, for the message)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", TruncatedSnapshotWarning)
        try:
            yield
        except TruncatedSnapshotWarning as w:
            raise IncompleteRunError(f"{what}: refused, a file of this finished run is cut short: {w}; "
                                     f"{REDO}") from None


def force_coverage_problem(last_time_s: Optional[float], n_steps: int, time_step_s: float,
                           force_every_steps: int) -> Optional[str]:
    """Why a force series ending at ``last_time_s`` cannot be a whole run of
    ``n_steps`` (None: it can). The last row is at most one output interval
    (plus round-off) before the last step."""
    end_s = n_steps * time_step_s
    if last_time_s is None:
        return f"no force rows (the run lasts {end_s:.6g} s)"
    if last_time_s < end_s - force_every_steps * time_step_s * 1.001 - 1e-12:
        return (f"the force series ends at t = {last_time_s:.6g} s, the run at {end_s:.6g} s "
                f"({n_steps} steps of {time_step_s:g} s)")
    return None


_STEP = re.compile(r"(\d+)(?=\D*$)")


def dump_series_problems(names: Sequence[str], every_steps: int, n_steps: Optional[int] = None,
                         sizes: Optional[Sequence[int]] = None) -> list[str]:
    """Gaps in a per-step dump series (``particles.<step>.txt``, one file each
    ``every_steps``), empty files, and (with ``n_steps``) a series that stops
    short of the run's last output. Pure: names and sizes in, problems out."""
    steps = []
    for name in names:
        m = _STEP.search(os.path.basename(name).replace(".gz", ""))
        if m:
            steps.append((int(m.group(1)), name))
    steps.sort()
    problems = []
    for (s0, _), (s1, n1) in zip(steps, steps[1:]):
        if every_steps > 0 and s1 - s0 > every_steps:
            problems.append(f"{n1}: the snapshots of steps {s0 + every_steps}..{s1 - every_steps} "
                            f"are missing before it (one every {every_steps} steps)")
    for name, size in zip(names, sizes or []):
        if size == 0:
            problems.append(f"{name}: empty")
    if n_steps is not None and every_steps > 0 and steps:
        last = (n_steps // every_steps) * every_steps
        if steps[-1][0] < last:
            problems.append(f"{steps[-1][1]}: the last snapshot, at step {steps[-1][0]}; the run's last "
                            f"output is at step {last}")
    return problems


def check_run_files(run_dir, params: dict) -> None:
    """Refuse a finished run whose force series or particle dumps are not
    whole (:class:`IncompleteRunError` naming each file). The step counts
    come from its ``params.yaml`` (``derived.n_steps``, ``time_step``,
    ``output.force_every``, ``output.dump_every_steps``); a scene without
    them (a deposit) is not checked here."""
    from .dumpio import find_dump_files, read_force_series
    run_dir = Path(run_dir)
    derived = params.get("derived") or {}
    out = params.get("output") or {}
    n_steps = derived.get("n_steps")
    dt = params.get("time_step")
    problems = []
    force = run_dir / "force.csv"
    if n_steps is not None and dt is not None and force.exists():
        with strict_files(str(run_dir)):
            t = read_force_series(force)["time_s"].to_numpy()
        p = force_coverage_problem(float(t[-1]) if len(t) else None, int(n_steps), float(dt),
                                   int(out.get("force_every", 1)))
        if p:
            problems.append(f"{force}: {p}")
    every = int(out.get("dump_every_steps") or 0)
    if every > 0:
        files = find_dump_files(run_dir / "dump", "particles")
        if not files:
            problems.append(f"{run_dir / 'dump'}: no particle snapshot (one every {every} steps expected)")
        problems += dump_series_problems(files, every, None if n_steps is None else int(n_steps),
                                         [os.path.getsize(f) for f in files])
    if problems:
        raise IncompleteRunError(f"{run_dir}: refused, this finished run's files are not whole: "
                                 + "; ".join(problems) + f"; {REDO}")
