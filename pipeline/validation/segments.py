"""The wall-time ledger of a resumable validation run (``wall_segments.json``):
one segment per start, written before the run starts so that it outlives a
kill; a killed segment ends at the run folder's last file write."""
from __future__ import annotations

import json
from pathlib import Path

__all__ = ["SEGMENTS_FILE", "close_killed_segment", "open_segment", "close_segment"]

SEGMENTS_FILE = "wall_segments.json"


def _last_alive(outdir: Path) -> float:
    """Time of the newest file write in ``outdir`` (and one level below): where a
    killed run last did something."""
    files = [f for f in list(outdir.iterdir()) + [g for d in outdir.iterdir() if d.is_dir()
                                                   for g in d.iterdir()]
             if f.is_file() and f.name != SEGMENTS_FILE]
    return max((f.stat().st_mtime for f in files), default=0.0)


def close_killed_segment(outdir: Path) -> bool:
    """Close the ledger's open segment (its run was killed) at the last file
    write in ``outdir``; call it before anything is written there again.
    Returns whether the last run was cut short: killed, or failed (a timeout)."""
    path = outdir / SEGMENTS_FILE
    segs = json.loads(path.read_text()) if path.exists() else []
    if not segs:
        return False
    if segs[-1].get("end") is not None:
        return segs[-1].get("ended") != "finished"
    s = segs[-1]
    s["end"] = max(s["start"], _last_alive(outdir))
    s.update(wall_s=s["end"] - s["start"], ended="killed (end = last file write)")
    path.write_text(json.dumps(segs, indent=1))
    return True


def open_segment(outdir: Path, t_start: float) -> list[dict]:
    """Append a segment starting at ``t_start`` (unix s) to ``outdir``'s wall-time
    ledger (a killed segment before it: closed by close_killed_segment).  The
    ledger is written before the run, so it outlives a kill."""
    path = outdir / SEGMENTS_FILE
    segs = json.loads(path.read_text()) if path.exists() else []
    segs.append({"start": t_start, "end": None, "wall_s": None})
    path.write_text(json.dumps(segs, indent=1))
    return segs


def close_segment(outdir: Path, segs: list[dict], t_end: float, ended: str = "finished") -> list[dict]:
    """Close the last (this run's) segment at ``t_end`` and write the ledger."""
    segs[-1].update(end=t_end, wall_s=t_end - segs[-1]["start"], ended=ended)
    (outdir / SEGMENTS_FILE).write_text(json.dumps(segs, indent=1))
    return segs
