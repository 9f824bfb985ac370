"""Fault injection on a small sweep: what a kill, a damaged file, a full disk
or a second sweep does to it (``workflow/scripts/faults.py``, ``make faults``).

Pure helpers first (Snakemake's log read into jobs, files' states, two Cd
tables compared, the Markdown report), then the process control (a sweep
started in its own session, its whole process tree killed with SIGKILL).

Snakemake's log, as 9.x prints it::

    rule scene_run:                 (or "localrule summarize_run:")
        output: R/runs/X/provenance.json
        jobid: 3
        wildcards: run=X
    ...
    Finished jobid: 3 (Rule: scene_run)
"""
from __future__ import annotations

import csv
import hashlib
import math
import re
import subprocess
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

from decks.procs import descendants, kill_tree  # noqa: F401  (re-exported)

__all__ = ["COST_COLUMNS", "Job", "parse_jobs", "running_jobs", "finished_outputs", "lock_refused",
           "thermo_rows", "file_state", "states", "changed", "compare_tables", "table_verdict",
           "markdown_report", "Sweep", "descendants", "kill_tree"]

#: cd_table columns that measure the machine, not the physics: they differ between any two runs
COST_COLUMNS = ("wall_time_s", "particle_steps_per_s")

#: what Snakemake prints when another instance holds the lock on some of the DAG's files
LOCK_MESSAGE = "Directory cannot be locked"

_RULE = re.compile(r"^(?:local)?rule (\S+):\s*$")
_FIELD = re.compile(r"^\s+(output|jobid|wildcards|log): (.*)$")
_FINISHED = re.compile(r"^Finished jobid: (\d+) \(Rule: (\S+)\)")


@dataclass
class Job:
    rule: str
    jobid: Optional[int] = None
    outputs: list = field(default_factory=list)
    wildcards: str = ""
    finished: bool = False


def parse_jobs(log_text: str) -> dict:
    """Snakemake's log -> {jobid: Job} for every job it started (target rules
    without output, ``all``, included); ``finished`` from its "Finished jobid" lines."""
    jobs, cur = {}, None
    for line in log_text.splitlines():
        m = _RULE.match(line)
        if m:
            cur = Job(m.group(1))
            continue
        f = _FIELD.match(line) if cur is not None else None
        if f:
            key, val = f.groups()
            if key == "output":
                cur.outputs = [s.strip() for s in val.split(",") if s.strip()]
            elif key == "wildcards":
                cur.wildcards = val.strip()
            elif key == "jobid":
                cur.jobid = int(val)
                jobs[cur.jobid] = cur
            continue
        if cur is not None and not line.startswith(" "):
            cur = None
        d = _FINISHED.match(line)
        if d and int(d.group(1)) in jobs:
            jobs[int(d.group(1))].finished = True
    return jobs


def running_jobs(jobs: dict) -> list:
    """The jobs started and not finished (at a kill: those it interrupted)."""
    return [j for j in jobs.values() if not j.finished]


def finished_outputs(jobs: dict) -> list:
    """The output files of the finished jobs."""
    return sorted({o for j in jobs.values() if j.finished for o in j.outputs})


def rules_started(jobs: dict) -> dict:
    """{rule: how many jobs of it started}, the ``all`` target left out."""
    return dict(Counter(j.rule for j in jobs.values() if j.rule != "all"))


def lock_refused(log_text: str) -> bool:
    return LOCK_MESSAGE in log_text


def thermo_rows(log_text: str) -> int:
    """Thermo rows in a LIGGGHTS log (lines starting with a step number after a
    ``Step`` header): how far a run has got."""
    n, inside = 0, False
    for line in log_text.splitlines():
        tok = line.split()
        if tok and tok[0] == "Step":
            inside = True
        elif inside and tok and tok[0].isdigit():
            n += 1
        elif tok and tok[0] == "Loop":
            inside = False
    return n


def file_state(path) -> Optional[tuple]:
    """(size, mtime_ns, sha256) of a file, None when it is not there."""
    p = Path(path)
    if not p.is_file():
        return None
    st = p.stat()
    return st.st_size, st.st_mtime_ns, hashlib.sha256(p.read_bytes()).hexdigest()


def states(paths) -> dict:
    return {str(p): file_state(p) for p in paths}


def changed(before: dict, after: dict) -> list:
    """The files whose size, mtime or content differ (or that went missing)."""
    return sorted(p for p, s in before.items() if after.get(p) != s)


def _read_csv(path) -> tuple[list, dict]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    return list(rows[0]), {r["run"]: r for r in rows}


def compare_tables(ref_path, path, cost_columns=COST_COLUMNS) -> dict:
    """Two cd_table.csv files, row by row (by ``run``), cell by cell as text.

    ``bitwise``: every cell but the cost columns identical (the physics of
    the two sweeps is the same to the last digit written); else the largest
    |dCd| relative to Cd and in units of the two runs' combined block-average
    error sqrt(sem_a^2 + sem_b^2)."""
    cols_a, a = _read_csv(ref_path)
    cols_b, b = _read_csv(path)
    out = {"rows": len(a), "same_runs": sorted(a) == sorted(b), "same_columns": cols_a == cols_b}
    diff_cols = sorted({c for r in a if r in b for c in cols_a
                        if c not in cost_columns and a[r].get(c) != b[r].get(c)})
    out["differing_columns"] = diff_cols
    out["bitwise"] = out["same_runs"] and out["same_columns"] and not diff_cols
    rel, in_sem = [], []
    for r in a:
        if r not in b:
            continue
        try:
            ca, cb = float(a[r]["Cd"]), float(b[r]["Cd"])
            sa, sb = float(a[r]["Cd_sem"] or "nan"), float(b[r]["Cd_sem"] or "nan")
        except (KeyError, ValueError):
            continue
        rel.append(abs(ca - cb) / abs(ca) if ca else math.inf)
        s = math.hypot(sa, sb)
        in_sem.append(abs(ca - cb) / s if s > 0 else (0.0 if ca == cb else math.inf))
    out["max_dCd_rel"] = max(rel) if rel else None
    out["max_dCd_in_sem"] = max(in_sem) if in_sem else None
    return out


def table_verdict(cmp: Optional[dict]) -> str:
    """One cell of the report: bitwise, within the error, or not."""
    if cmp is None:
        return "no table"
    if not cmp["same_runs"]:
        return "**other runs**"
    if cmp["bitwise"]:
        return f"bitwise ({cmp['rows']} rows; cost columns excepted)"
    ok = cmp["max_dCd_in_sem"] is not None and cmp["max_dCd_in_sem"] <= 2.0
    return (f"{'within' if ok else '**outside**'} the block-average error: max |dCd| = "
            f"{cmp['max_dCd_rel']:.2%} of Cd, {cmp['max_dCd_in_sem']:.2f} sem "
            f"({', '.join(cmp['differing_columns'][:6])} differ)")


def markdown_report(meta: dict, cases: list) -> str:
    """The report: one section a case, each a list of ``(what, value)`` rows;
    ``meta["commit"]``: the code it describes (``+dirty``: uncommitted changes).
    ``meta["paths"]`` ({absolute path: placeholder}) names this machine's
    folders by placeholders, so the report reads the same from any checkout."""
    lines = ["# Faults survived, nothing lost", "",
             f"Written by `{meta['command']}` at commit `{meta['commit']}` on {meta['date']} "
             f"({meta['machine']}).", "",
             meta.get("intro", ""), ""]
    for c in cases:
        lines += [f"## {c['title']}", "", f"Result: **{'pass' if c['ok'] else 'FAIL'}**", "",
                  "| | |", "|---|---|"]
        for k, v in c["rows"]:
            lines.append(f"| {k} | {str(v).replace('|', '/')} |")
        lines.append("")
        for note in c.get("notes", []):
            lines += [note, ""]
    text = "\n".join(lines).rstrip() + "\n"
    for path, name in sorted((meta.get("paths") or {}).items(), key=lambda kv: -len(kv[0])):
        text = text.replace(path, name)          # the longest first: a folder inside another
    return text


# --------------------------------------------------------------------------- #
# processes
# --------------------------------------------------------------------------- #

class Sweep:
    """One Snakemake command, run in its own session with its output in a file."""

    def __init__(self, argv: list, cwd: Path, log: Path, env: Optional[dict] = None):
        self.argv, self.cwd, self.log_path, self.env = argv, Path(cwd), Path(log), env
        self.proc: Optional[subprocess.Popen] = None
        self.t0 = None

    def start(self) -> "Sweep":
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(self.log_path, "w")
        self.t0 = time.time()
        self.proc = subprocess.Popen(self.argv, cwd=self.cwd, stdout=fh, stderr=subprocess.STDOUT,
                                     env=self.env, start_new_session=True)
        fh.close()
        return self

    def log(self) -> str:
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def jobs(self) -> dict:
        return parse_jobs(self.log())

    def elapsed_s(self) -> float:
        return time.time() - self.t0

    def wait(self, timeout_s: float) -> int:
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            kill_tree(self.proc.pid)
            self.proc.wait()
            raise RuntimeError(f"{' '.join(self.argv)}: still running after {timeout_s:.0f} s, killed "
                               f"(log: {self.log_path})") from None

    def run(self, timeout_s: float) -> int:
        return self.start().wait(timeout_s)

    def wait_until(self, ready: Callable[["Sweep"], bool], timeout_s: float, poll_s: float = 0.2) -> bool:
        """Poll ``ready(self)`` until it holds (True), or the sweep ends or the
        time is up (False)."""
        t_end = time.time() + timeout_s
        while time.time() < t_end:
            if ready(self):
                return True
            if self.proc.poll() is not None:
                return False
            time.sleep(poll_s)
        return False

    def kill(self) -> list:
        pids = kill_tree(self.proc.pid)
        self.proc.wait()
        return pids
