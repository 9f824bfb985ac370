"""How far a running LIGGGHTS run is, from its live log and its params.yaml
(workflow/scripts/progress.py, ``make progress``).

The scene decks print ``cpu`` as the last thermo column: the wall time in
seconds since the current ``run`` command started (LIGGGHTS resets it at each
``run``; the cannon runs in chunks, the deposit in rest checks). A finished
``run`` leaves a ``Loop time of T on N procs for S steps`` line. The speed so
far is then (sum of S + the steps of the open block) / (sum of T + its last
``cpu``), and the time remaining is the steps still to run at that speed: the
mean speed of the run so far, so a run that speeds up (a cannon losing its
passed grains) is told a little too long.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import yaml

_loop = re.compile(r"^Loop time of (\S+) on \d+ procs for (\d+) steps", re.M)


def thermo_blocks(log_text: str) -> list[dict]:
    """The thermo blocks of a LIGGGHTS log, in order: ``{"columns": [...],
    "rows": [[numbers]], "loop": (time_s, steps) or None}``; a row is a line of
    numbers as many as the header's columns (warnings between rows skipped)."""
    blocks: list[dict] = []
    cur = None
    for line in log_text.splitlines():
        tok = line.split()
        if tok and tok[0] == "Step":
            cur = {"columns": [t.lower() for t in tok], "rows": [], "loop": None}
            blocks.append(cur)
            continue
        if cur is None:
            continue
        m = _loop.match(line)
        if m:
            cur["loop"] = (float(m.group(1)), int(m.group(2)))
            cur = None
            continue
        if len(tok) == len(cur["columns"]):
            try:
                cur["rows"].append([float(t) for t in tok])
            except ValueError:
                pass
    return blocks


def log_progress(log_text: str, end_step: int | None = None) -> dict:
    """{step, grains, steps_timed, wall_s, steps_per_s, eta_s} of a log:
    the last thermo row's step and atom count, the steps and wall time the
    ``cpu`` column and the loop-time lines account for, the speed, and the
    wall time left to ``end_step`` (None without one, or without timing)."""
    out = {"step": 0, "grains": None, "steps_timed": 0, "wall_s": 0.0, "steps_per_s": None, "eta_s": None}
    blocks = thermo_blocks(log_text)
    for b in blocks:
        if b["rows"]:
            out["step"] = int(b["rows"][-1][0])
            if "atoms" in b["columns"]:
                out["grains"] = int(b["rows"][-1][b["columns"].index("atoms")])
        if b["loop"] is not None:
            t, s = b["loop"]
            out["wall_s"] += t
            out["steps_timed"] += s
        elif "cpu" in b["columns"] and len(b["rows"]) >= 2:    # the open block
            k = b["columns"].index("cpu")
            out["wall_s"] += b["rows"][-1][k]
            out["steps_timed"] += int(b["rows"][-1][0] - b["rows"][0][0])
    if out["wall_s"] > 0 and out["steps_timed"] > 0:
        out["steps_per_s"] = out["steps_timed"] / out["wall_s"]
        if end_step is not None:
            out["eta_s"] = max(0, end_step - out["step"]) / out["steps_per_s"]
    return out


def _end_step(params: dict, dt_s: float) -> tuple[int | None, str]:
    """The step a run ends at, and how that end is known."""
    derived = params.get("derived") or {}
    for key in ("n_steps", "n_steps_flow"):
        if derived.get(key):
            return int(derived[key]), "the deck's steps"
    rest = params.get("rest") or {}
    if params.get("scene") == "deposit" and rest.get("max_time") and dt_s > 0:
        # a deposit stops once at rest: its end is a bound
        return int(math.ceil(float(rest["max_time"]) / dt_s)), "at most (stops once at rest)"
    return None, "unknown"


def run_state(run_dir: Path) -> dict:
    """run, state (done / running / failed / pending), step, steps (the end
    step), t_s and t_end_s (simulated), grains, steps_per_s, eta_s (wall
    time left, s) and end (how the end is known) of a run or sample folder."""
    run_dir = Path(run_dir)
    out = {"run": run_dir.name, "state": "pending", "step": 0, "steps": None, "t_s": 0.0, "t_end_s": None,
           "grains": None, "steps_per_s": None, "eta_s": None, "end": "unknown"}
    params = run_dir / "params.yaml"
    p = (yaml.safe_load(params.read_text()) or {}) if params.exists() else {}
    dt = float(p.get("time_step") or 0.0)
    out["steps"], out["end"] = _end_step(p, dt)
    if out["steps"] is not None:
        out["t_end_s"] = out["steps"] * dt
    log = run_dir / "log.liggghts"
    if log.exists():
        text = log.read_text(errors="replace")
        lp = log_progress(text, out["steps"])
        out.update(step=lp["step"], grains=lp["grains"], steps_per_s=lp["steps_per_s"], eta_s=lp["eta_s"])
        out["t_s"] = out["step"] * dt
        out["state"] = "failed" if "ERROR" in text else "running"
    if (run_dir / "provenance.json").exists() or (run_dir / "result.json").exists():   # sweep / validation run
        out.update(state="done", eta_s=None)
    return out


def duration(seconds: float | None) -> str:
    """A wall time for people: 42 s, 7 min 5 s, 3 h 12 min."""
    if seconds is None or not math.isfinite(seconds):
        return "-"
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"
