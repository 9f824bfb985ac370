"""The fault cases of ``make faults`` (issue 20), each on a small sweep of its
own under a scratch folder: the reference sweep with a second one started
beside it (the lock), SIGKILL of the whole sweep during a deposit, a
cannon's flow and the reductions, then the same command again; damaged
files in a finished sweep; a disk that fills.

Every sweep runs from a copy of the checkout (its own ``.snakemake``): after
a SIGKILL, Snakemake's lock stays behind and ``snakemake --unlock`` removes
the whole lock folder of its checkout, every other sweep's locks included;
in a copy that touches no one else's sweep. The copy's own ``decks`` and
``postproc`` are imported (``PYTHONPATH``), so edits made meanwhile in the
original checkout do not change a sweep half-way.
"""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

from decks import procs
from pipeline import faults as F

#: the cases besides the reference and the lock (``--only``)
ALL_CASES = ("deposit", "flow", "reduction", "corrupt", "full", "full_mid_run", "full_reduction", "crash",
             "resume_bias")

#: restart files every 10 ms of the cannon's flow, so that a cannon killed mid-flow resumes from one
OVERLAY = """# make faults: config/tiny.yaml with restart files in the cannon's flow
scene_defaults:
  cannon:
    output: {restart_every_s: 0.01}
"""


@dataclass
class Env:
    work: Path
    checkout: Path
    py: str
    configs: list
    ranks: int = 2
    timeout_s: float = 1200.0
    env: dict = field(default_factory=dict)

    def argv(self, results: Path, extra=()) -> list:
        # what `make run CONFIG=...` runs (Makefile), with the results folder of the case
        return [self.py, "-m", "snakemake", "--cores", str(self.ranks), "--configfile", *self.configs,
                "--config", f"ranks={self.ranks}", f"results={results}", "--rerun-incomplete", *extra]

    def sweep(self, name: str, results: Path, extra=()) -> F.Sweep:
        return F.Sweep(self.argv(results, extra), self.checkout, self.work / "logs" / f"{name}.log", self.env)

    def command_text(self) -> str:
        return " ".join(["snakemake"] + self.argv(Path("<case>/results"))[3:])


def make_checkout(src: Path, dst: Path) -> Path:
    """A copy of the checkout's tracked and untracked (not ignored) files, and
    the built plugin, at ``dst`` (made afresh)."""
    if dst.exists():
        shutil.rmtree(dst)
    names = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=src, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for n in [n for n in names if n] + ["build/libwalton_contact.so"]:
        s = src / n
        if s.is_file():
            (dst / n).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(s, dst / n)
    return dst


def setup(src: Path, work: Path, py: str, ranks: int, timeout_s: float) -> Env:
    """``work`` made afresh: a case's results folder left from an earlier try would be resumed."""
    subprocess.run(["umount", str(work / "full")], capture_output=True)
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    checkout = make_checkout(src, work / "checkout")
    overlay = work / "faults_overlay.yaml"
    overlay.write_text(OVERLAY)
    env = dict(os.environ, PYTHONPATH=str(checkout))
    return Env(work, checkout, py, ["config/tiny.yaml", str(overlay)], ranks, timeout_s, env)


# --------------------------------------------------------------------------- #
# what the sweeps left
# --------------------------------------------------------------------------- #

def same_bytes(ref_root: Path, root: Path, pattern: str) -> tuple[int, int]:
    """(equal, compared): files matching ``pattern`` under ``root`` whose bytes
    equal the reference sweep's file at the same place."""
    eq = n = 0
    for f in sorted(root.glob(pattern)):
        r = ref_root / f.relative_to(root)
        if r.is_file():
            n += 1
            eq += r.read_bytes() == f.read_bytes()
    return eq, n


def determinism_rows(ref: Path, results: Path) -> list:
    rows = []
    for what, pat in (("deposit sample.data", "samples/*/sample.data"), ("force.csv", "runs/*/force.csv")):
        eq, n = same_bytes(ref, results, pat)
        rows.append((f"{what} bitwise equal to the reference's", f"{eq} of {n}"))
    resumed = sorted(p.parent.name for p in results.glob("runs/*/resumed_from.txt"))
    rows.append(("runs resumed from a restart file", ", ".join(resumed) or "none"))
    return rows


def _fmt_jobs(jobs) -> str:
    return ", ".join(f"{j.rule}" + (f" ({j.wildcards})" if j.wildcards else "") for j in jobs) or "none"


def _rerun_text(jobs: dict) -> str:
    return ", ".join(f"{r} x{n}" for r, n in sorted(F.rules_started(jobs).items())) or "nothing"


def _quote_error(text: str) -> str:
    for line in text.splitlines():
        if line.startswith("Error in rule") or "exit status" in line:
            return f"`{line.strip()[:200]}`"
    return "none"


def _lock_line(text: str) -> str:
    for line in text.splitlines():
        if F.LOCK_MESSAGE in line:
            return line.strip()
    return ""


# --------------------------------------------------------------------------- #
# the cases
# --------------------------------------------------------------------------- #

def _finished_states(jobs: dict) -> tuple[list, dict]:
    """The outputs of ``jobs``' finished jobs that exist, and their states (what a
    rerun must leave as they are)."""
    done = [o for o in F.finished_outputs(jobs) if Path(o).is_file()]
    return done, F.states(done)


def _timed_run(sweep, timeout_s: float) -> tuple:
    """Run ``sweep`` to its end: (exit code, wall seconds, its jobs, the finished
    outputs that exist, their states)."""
    t0 = time.time()
    rc = sweep.run(timeout_s)
    seconds = time.time() - t0
    jobs = sweep.jobs()
    return (rc, seconds, jobs, *_finished_states(jobs))


def case_reference_and_lock(env: Env) -> tuple[dict, Path]:
    """The uninterrupted reference sweep, and the same command started again
    beside it once it holds the lock: refused, the first unharmed."""
    R = env.work / "ref" / "results"
    first = env.sweep("ref", R).start()
    held = first.wait_until(lambda s: bool(s.jobs()), 300)     # the lock is taken before the first job
    t_second = first.elapsed_s()
    second = env.sweep("ref_second", R)
    t0 = time.time()
    rc2 = second.run(300)
    dt2 = time.time() - t0
    rc1 = first.wait(env.timeout_s)
    jobs2 = second.jobs()
    ok = (held and rc2 != 0 and F.lock_refused(second.log()) and not jobs2 and rc1 == 0
          and (R / "cd_table.csv").exists())
    rows = [("first sweep", f"exit {rc1}, {first.elapsed_s():.0f} s, ran {_rerun_text(first.jobs())}"),
            ("second sweep (same command, same checkout)",
             f"started {t_second:.1f} s after the first (its first job running), exit {rc2} after {dt2:.1f} s, "
             f"jobs started: {len(jobs2)}"),
            ("second sweep's message", f"`{_lock_line(second.log())}`"),
            ("the first's table", "written" if (R / "cd_table.csv").exists() else "**missing**")]
    return {"title": "4. Two sweeps at once in one checkout", "ok": ok, "rows": rows,
            "notes": ["The first sweep is the reference of the other cases: their tables are compared "
                      "with it, so 'the first unharmed' is also checked against three more sweeps."]}, R


def ready_deposit(R: Path):
    def ready(s: F.Sweep) -> bool:
        if not any(j.rule == "sample" for j in F.running_jobs(s.jobs())):
            return False
        return any(F.thermo_rows(p.read_text(errors="replace")) >= 3 for p in R.glob("samples/*/log.liggghts"))
    return ready


def ready_flow(R: Path):
    """The second cannon run, once it has written a whole restart file (so the
    rerun can resume from one)."""
    from decks.scenes.runner import last_output_mtime_ns, split_restarts

    def ready(s: F.Sweep) -> bool:
        jobs = s.jobs()
        if sum(j.rule == "scene_run" and j.finished for j in jobs.values()) < 1:
            return False
        for j in F.running_jobs(jobs):
            if j.rule == "scene_run" and j.wildcards.startswith("run="):
                d = R / "runs" / j.wildcards[4:]
                rs = [(f, f.stat().st_mtime_ns) for f in (d / "restart").glob("flow.*.restart")]
                if rs and split_restarts(rs, last_output_mtime_ns(d))[0]:
                    return True
        return False
    return ready


def ready_reduction(R: Path):
    def ready(s: F.Sweep) -> bool:
        return any(j.rule in ("summarize_run", "cd_table", "cd_fits", "report") for j in F.running_jobs(s.jobs()))
    return ready


def case_kill(env: Env, name: str, title: str, moment: str, ready, ref: Path) -> tuple[dict, Path]:
    """SIGKILL the whole sweep at ``ready``, then the same command again."""
    R = env.work / name / "results"
    first = env.sweep(f"{name}_killed", R).start()
    hit = first.wait_until(ready, env.timeout_s)
    t_kill = first.elapsed_s()
    jobs1 = first.jobs()
    interrupted = F.running_jobs(jobs1)
    if hit:
        pids = first.kill()
    else:
        pids = []
        first.wait(env.timeout_s)
    done, before = _finished_states(jobs1)
    verdict, rows2 = _rerun_rows(env, name, R, ref, before)
    ok = hit and verdict["rc"] == 0 and not verdict["recomputed"] and not verdict["touched"] and verdict["equal"]
    rows = [("killed", f"{moment}: SIGKILL of {len(pids)} processes (Snakemake, its job shells, "
                       f"python, mpirun, liggghts) {t_kill:.1f} s into the sweep" if hit else
             "**the moment was never reached** (the sweep ended first)"),
            ("jobs interrupted", _fmt_jobs(interrupted)),
            ("finished before the kill", f"{len(done)} output files ({_rerun_text({i: j for i, j in jobs1.items() if j.finished})})"),
            ] + rows2
    rows += determinism_rows(ref, R)
    return {"title": title, "ok": ok, "rows": rows}, R


def _plateau_dump(run: Path) -> Path:
    """The particle snapshot nearest the middle of the run's plateau (one the reduction reads)."""
    import json

    import yaml
    s = json.loads((run / "summary.json").read_text())
    dt = float(yaml.safe_load((run / "params.yaml").read_text())["time_step"])
    t_mid = 0.5 * (s["plateau"]["t_start_s"] + s["plateau"]["t_end_s"])
    files = sorted((run / "dump").glob("particles.*.txt"), key=lambda f: abs(int(f.name.split(".")[1]) * dt - t_mid))
    return files[0]


def case_corrupt(env: Env, ref: Path) -> dict:
    """On a copy of the finished reference sweep (mtimes kept, so it is up to
    date): a particle dump of a run's plateau cut in half, that run's summary
    and the table removed (so that both are made again; Snakemake does not
    remake a missing intermediate file whose table is up to date); then the
    deposit's sample cut in half (Snakemake reruns every run on it)."""
    R = env.work / "corrupt" / "results"
    shutil.copytree(ref, R, symlinks=True)
    runs = sorted(p.parent for p in R.glob("runs/*/summary.json"))
    run = runs[0]
    dump = _plateau_dump(run)
    raw = dump.read_bytes()
    dump.write_bytes(raw[: len(raw) // 2])
    table = R / "cd_table.csv"
    (run / "summary.json").unlink()
    table.unlink()
    s1 = env.sweep("corrupt_dump", R)
    rc1 = s1.run(env.timeout_s)
    slog = (R / "logs" / f"summary_{run.name}.log").read_text(errors="replace")
    named1 = str(dump.name) in slog and "cut short" in slog
    no_table1 = not table.exists()
    others = [p for p in runs if p != run and (p / "summary.json").exists()]
    sample = sorted(R.glob("samples/*/sample.data"))[0]
    raw = sample.read_bytes()
    sample.write_bytes(raw[: len(raw) // 2])
    s2 = env.sweep("corrupt_sample", R)
    rc2 = s2.run(env.timeout_s)
    rlogs = " ".join(p.read_text(errors="replace") for p in R.glob("logs/run_*.log"))
    named2 = str(sample.name) in rlogs and "cut short" in rlogs
    no_table2 = not table.exists()
    ok = rc1 != 0 and named1 and no_table1 and not (run / "summary.json").exists() and \
        rc2 != 0 and named2 and no_table2

    def quote(text, key):
        for line in text.splitlines():
            if key in line:
                return f"`{line.strip()[:400]}`"
        return "**no such line**"
    rows = [("dump cut in half", f"{dump.relative_to(R)} (in the plateau); that run's summary.json and "
                                 f"cd_table.csv removed"),
            ("sweep again", f"exit {rc1}; jobs: {_rerun_text(s1.jobs())}"),
            ("summarize_run's error", quote(slog.replace(str(env.work), "$FAULTS_DIR"), "refused")),
            ("summary.json of that run", "absent" if not (run / "summary.json").exists() else "**written**"),
            ("the other runs' summaries", f"{len(others)} of {len(runs) - 1} kept"),
            ("cd_table.csv", "not built" if no_table1 else "**built**"),
            ("sample.data cut in half", f"{sample.relative_to(R)} (newer than the runs: Snakemake reruns each)"),
            ("sweep again ", f"exit {rc2}; jobs: {_rerun_text(s2.jobs())}"),
            ("the runs' error", quote(rlogs.replace(str(env.work), "$FAULTS_DIR"), "cut short")),
            ("cd_table.csv ", "not built" if no_table2 else "**built**")]
    notes = ["A restart file cut short is never read: LIGGGHTS 3.8 does not fail on one, it spins "
             "and writes its log without end (tried by hand: a restart file cut to half its size kept "
             "`liggghts` busy, SIGTERM caught and ignored, until its output had filled the 67 GB free on "
             "the disk). `decks.scenes.runner.split_restarts` drops a restart file modified after the "
             "run's last force row or log line (the one a kill interrupted), and the run continues from "
             "the other one or afresh (unit tests: tests/test_faults_files.py)."]
    return {"title": "2. A truncated dump or sample file", "ok": ok, "rows": rows, "notes": notes}


def _tree_bytes(paths) -> int:
    # tmpfs counts whole pages
    return sum(-(-f.stat().st_size // 4096) * 4096 for p in paths for f in ([p] if p.is_file() else p.rglob("*"))
               if f.is_file())


def case_disk_full(env: Env, ref: Path) -> dict:
    """The results folder on a tmpfs that fills half-way through the second
    cannon run; then the tmpfs made larger and the same command again."""
    mnt = env.work / "full"
    size = _fills_mid_second_run(ref)
    err = _mount_tmpfs(mnt, size)
    if err:
        return {"title": "3. A disk that fills", "ok": False, "rows": [("tmpfs", f"**not mounted**: {err}")]}
    try:
        R = mnt / "results"
        s1 = env.sweep("full_disk", R)
        rc1, t1, jobs1, done, before = _timed_run(s1, env.timeout_s)
        eq, n = same_bytes(ref, R, "runs/*/force.csv")
        finished_runs = [Path(o).parent for o in done if o.endswith("provenance.json")]
        intact = sum(same_bytes(ref, d.parent.parent, f"runs/{d.name}/force.csv")[0] for d in finished_runs)
        leftovers = [str(p) for p in R.rglob(".*.tmp")]
        text = s1.log() + " ".join(p.read_text(errors="replace") for p in R.glob("logs/*.log"))
        enospc = "No space left on device" in text
        err = next((line.strip() for line in text.replace(str(env.work), "$FAULTS_DIR").splitlines()
                    if "No space left" in line), "")
        subprocess.run(["mount", "-o", "remount,size=2g", str(mnt)], check=True)
        s2 = env.sweep("full_disk_again", R)
        t0 = time.time()
        rc2 = s2.run(env.timeout_s)
        t2 = time.time() - t0
        jobs2 = s2.jobs()
        recomputed = sorted({o for j in jobs2.values() for o in j.outputs if o in before})
        touched = F.changed(before, F.states(before))
        cmp = F.compare_tables(ref / "cd_table.csv", R / "cd_table.csv") if (R / "cd_table.csv").exists() else None
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)
    # the job's own error goes to its log, on the full disk: it may be lost; Snakemake's is not
    ok = (rc1 != 0 and enospc and intact == len(finished_runs) and not leftovers and rc2 == 0
          and not recomputed and not touched and cmp is not None and cmp["bitwise"])
    rows = [("results folder", f"a tmpfs of {size / 1e6:.1f} MB (the reference's deposit and logs, and 1.5 of its "
                               f"{sum(p.is_dir() for p in (ref / 'runs').iterdir())} run folders)"),
            ("sweep", f"exit {rc1} after {t1:.0f} s; finished: {_rerun_text({i: j for i, j in jobs1.items() if j.finished})}; "
                      f"interrupted: {_fmt_jobs(F.running_jobs(jobs1))}"),
            ("the error", f"`{err[:300]}`" if enospc else "no 'No space left on device' in Snakemake's output "
                          "or the job logs (those are on the full disk); Snakemake's: "
                          + _quote_error(s1.log().replace(str(env.work), "$FAULTS_DIR"))),
            ("finished runs' force.csv bitwise equal to the reference's", f"{intact} of {len(finished_runs)} "
                                                                         f"(all run folders: {eq} of {n})"),
            ("temporary files left", ", ".join(leftovers) or "none"),
            ("tmpfs made 2 GB, same command again", f"exit {rc2} after {t2:.0f} s; jobs: {_rerun_text(jobs2)}"),
            ("finished outputs recomputed / changed", f"{', '.join(recomputed) or 'none'} / {', '.join(touched) or 'none'}"),
            ("cd_table.csv against the reference", F.table_verdict(cmp))]
    return {"title": "3. A disk that fills", "ok": ok, "rows": rows,
            "notes": ["A real filesystem that fills (tmpfs, as root), not a simulation; the writers' "
                      "ENOSPC and EACCES are also unit-tested by patching (tests/test_faults_files.py). "
                      "A run is refused before it starts when its output (an upper bound: "
                      "decks.run_size.output_bytes) does not fit in the free space "
                      "(decks.scenes.runner.check_free_space): its message reaches its log while the disk "
                      "still has room, and no run is cut short by a full disk."]}


def _liggghts_ranks(sweep: F.Sweep) -> list:
    """The LIGGGHTS processes (MPI ranks) of a running sweep."""
    out = []
    for pid in F.descendants(sweep.proc.pid):
        try:
            if Path(f"/proc/{pid}/comm").read_text().strip() == "liggghts":
                out.append(pid)
        except OSError:
            continue
    return sorted(out)


def _rerun_rows(env: Env, name: str, R: Path, ref: Path, before: dict) -> tuple[dict, list]:
    """The same command again after a fault: (verdict parts, report rows)."""
    again = env.sweep(f"{name}_again", R)
    t0 = time.time()
    rc = again.run(env.timeout_s)
    unlocked = False
    if rc != 0 and F.lock_refused(again.log()):
        unlocked = True
        env.sweep(f"{name}_unlock", R, ["--unlock"]).run(300)
        again = env.sweep(f"{name}_again2", R)
        rc = again.run(env.timeout_s)
    t_again = time.time() - t0
    jobs2 = again.jobs()
    recomputed = sorted({o for j in jobs2.values() for o in j.outputs if o in before})
    touched = F.changed(before, F.states(before))
    cmp = F.compare_tables(ref / "cd_table.csv", R / "cd_table.csv") if (R / "cd_table.csv").exists() else None
    equal = cmp is not None and (cmp["bitwise"] or (cmp["max_dCd_in_sem"] or 0) <= 2.0)
    rows = [("same command again", f"exit {rc} after {t_again:.0f} s" +
             ("; refused first by the killed sweep's stale lock, run after `snakemake --unlock` (same arguments)"
              if unlocked else "")),
            ("jobs the second time", _rerun_text(jobs2)),
            ("finished outputs recomputed", ", ".join(recomputed) or "none"),
            ("finished outputs changed (size, mtime, sha256)", ", ".join(touched) or "none"),
            ("cd_table.csv against the reference", F.table_verdict(cmp))]
    return {"rc": rc, "recomputed": recomputed, "touched": touched, "equal": equal, "jobs": jobs2}, rows


def case_rank_crash(env: Env, ref: Path) -> dict:
    """One LIGGGHTS rank of the second cannon run killed by SIGSEGV (a crash, as a
    segmentation fault ends it) while Snakemake lives: the job fails, no rank is
    left running, nothing finished is lost; then the same command again."""
    import signal
    name = "crash"
    R = env.work / name / "results"
    first = env.sweep(f"{name}_first", R).start()
    hit = first.wait_until(ready_flow(R), env.timeout_s)
    ranks = _liggghts_ranks(first) if hit else []
    t_crash = first.elapsed_s()
    if ranks:
        os.kill(ranks[-1], signal.SIGSEGV)
    rc1 = first.wait(env.timeout_s)
    jobs1 = first.jobs()
    # a rank that ended but whose parent has not reaped it yet (a zombie: it writes
    # nothing more) is gone, as decks.procs.reap_ranks counts it
    left = [p for p in ranks if procs.alive(p)]
    zombies = [p for p in ranks if Path(f"/proc/{p}").exists() and not procs.alive(p)]
    failed = [j for j in F.running_jobs(jobs1) if j.rule == "scene_run"]
    text = first.log()
    err = next((line.strip() for line in text.splitlines() if line.startswith("Error in rule")), "")
    done, before = _finished_states(jobs1)
    verdict, rows2 = _rerun_rows(env, name, R, ref, before)
    ok = (bool(ranks) and rc1 != 0 and not left and bool(failed) and verdict["rc"] == 0
          and not verdict["recomputed"] and not verdict["touched"] and verdict["equal"])
    rows = [("crash", f"SIGSEGV to one of the {len(ranks)} LIGGGHTS ranks (pid {ranks[-1]}) of the second "
                      f"cannon run, once it had written a whole restart file, {t_crash:.1f} s into the sweep"
             if ranks else "**no LIGGGHTS rank found** (the moment was never reached)"),
            ("Snakemake", f"alive; exit {rc1}; {err or 'no Error line'}"),
            ("job failed", _fmt_jobs(failed)),
            ("ranks left running after the sweep ended", (", ".join(map(str, left)) or "none")
             + (f" ({len(zombies)} ended and not yet reaped by their parent: zombies, which write nothing)"
                if zombies else "")),
            ("finished before the crash", f"{len(done)} output files")] + rows2
    rows += determinism_rows(ref, R)
    return {"title": "5. A LIGGGHTS rank crashes (SIGSEGV) while Snakemake lives", "ok": ok, "rows": rows,
            "notes": ["mpirun sees its rank die and ends the others; the rule fails and Snakemake removes "
                      "its declared outputs (provenance.json), so the run is not taken for finished; the "
                      "run folder and its restart files stay, and the same command resumes it."]}


def _fills_mid_second_run(ref: Path) -> int:
    """A tmpfs size (bytes) that the reference sweep fills half-way through its second run:
    its deposit and logs, and 1.5 of its run folders."""
    runs = sorted(p for p in (ref / "runs").iterdir() if p.is_dir())
    return _tree_bytes([ref / "samples", ref / "logs"]) + int(1.5 * _tree_bytes(runs) / len(runs))


def _mount_tmpfs(mnt: Path, size: int) -> str:
    mnt.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)],
                       capture_output=True, text=True)
    return "" if r.returncode == 0 else (r.stderr.strip() or f"mount exit {r.returncode}")


def case_disk_full_mid_run(env: Env, ref: Path) -> dict:
    """The pre-flight estimate switched off (decks.scenes.runner.SKIP_SPACE_CHECK_ENV):
    the results folder on a tmpfs that fills while the second cannon run writes its
    dumps; then the tmpfs made larger and the same command again."""
    from decks.scenes.runner import SKIP_SPACE_CHECK_ENV
    name = "full_mid_run"
    mnt = env.work / name
    size = _fills_mid_second_run(ref)
    err = _mount_tmpfs(mnt, size)
    if err:
        return {"title": "3b. A disk that fills during a LIGGGHTS run", "ok": False,
                "rows": [("tmpfs", f"**not mounted**: {err}")]}
    try:
        R = mnt / "results"
        off = Env(env.work, env.checkout, env.py, env.configs, env.ranks, env.timeout_s,
                  dict(env.env, **{SKIP_SPACE_CHECK_ENV: "1"}))
        s1 = off.sweep(f"{name}_first", R)
        rc1, t1, jobs1, done, before = _timed_run(s1, env.timeout_s)
        text = s1.log() + " ".join(p.read_text(errors="replace") for p in R.glob("logs/*.log"))
        enospc = "No space left on device" in text
        msg = next((line.strip() for line in text.replace(str(env.work), "$FAULTS_DIR").splitlines()
                    if "No space left" in line), "")
        finished_runs = [Path(o).parent for o in done if o.endswith("provenance.json")]
        intact = sum(same_bytes(ref, d.parent.parent, f"runs/{d.name}/force.csv")[0] for d in finished_runs)
        leftovers = [str(p) for p in R.rglob(".*.tmp")]
        subprocess.run(["mount", "-o", "remount,size=2g", str(mnt)], check=True)
        verdict, rows2 = _rerun_rows(env, name, R, ref, before)
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)
    # the run's own message may be lost (its log is on the full disk): a row says whether it came through
    ok = (rc1 != 0 and intact == len(finished_runs) and not leftovers and verdict["rc"] == 0
          and not verdict["recomputed"] and not verdict["touched"] and verdict["equal"])
    rows = [("results folder", f"a tmpfs of {size / 1e6:.1f} MB, the pre-flight estimate off "
                               f"({SKIP_SPACE_CHECK_ENV}=1)"),
            ("sweep", f"exit {rc1} after {t1:.0f} s; finished: "
                      f"{_rerun_text({i: j for i, j in jobs1.items() if j.finished})}; "
                      f"failed: {_fmt_jobs(F.running_jobs(jobs1))}"),
            ("the error", f"`{msg[:300]}`" if enospc else "no 'No space left on device' in Snakemake's "
                          "output or the job logs (those on the full disk: lost)"),
            ("finished runs' force.csv bitwise equal to the reference's", f"{intact} of {len(finished_runs)}"),
            ("temporary files left", ", ".join(leftovers) or "none")] + rows2
    return {"title": "3b. A disk that fills during a LIGGGHTS run (the pre-flight estimate off)", "ok": ok,
            "rows": rows,
            "notes": ["LIGGGHTS 3.8 does not check its writes: on a full disk it runs on and exits 0 with "
                      "dumps or force rows lost. decks.scenes.runner.check_disk_not_full fails a run that "
                      "ends with less than 1 MiB free, its folder kept, so Snakemake does not take it for "
                      "finished and the same command resumes it."]}


def case_disk_full_reduction(env: Env, ref: Path) -> dict:
    """A copy of the finished reference sweep on a tmpfs with no room for the
    reductions' outputs (summaries, plots, table): every run's summary and the
    table removed, the reductions run; then the tmpfs made larger and again."""
    name = "full_reduction"
    mnt = env.work / name
    size = _tree_bytes([ref]) + 64 * 1024
    err = _mount_tmpfs(mnt, size)
    if err:
        return {"title": "3c. A disk that fills during the reductions", "ok": False,
                "rows": [("tmpfs", f"**not mounted**: {err}")]}
    try:
        R = mnt / "results"
        shutil.copytree(ref, R, symlinks=True)
        removed = []
        for f in sorted(R.glob("runs/*/summary.json")) + [R / "cd_table.csv", R / "cd_fits.csv"]:
            if f.exists():
                f.unlink()
                removed.append(str(f.relative_to(R)))
        # fill what is left, so that the first summary does not fit
        free = shutil.disk_usage(mnt).free
        filler = mnt / "filler"
        with open(filler, "wb") as fh:
            fh.write(b"\0" * max(free - 8 * 1024, 0))
        inputs = sorted(R.glob("runs/*/force.csv")) + sorted(R.glob("runs/*/provenance.json"))
        before = F.states(inputs)
        s1 = env.sweep(f"{name}_first", R)
        rc1 = s1.run(env.timeout_s)
        text = s1.log() + " ".join(p.read_text(errors="replace") for p in R.glob("logs/summary_*.log"))
        enospc = "No space left on device" in text or "cannot write it" in text
        half = [str(p.relative_to(R)) for p in R.glob("runs/*/summary.json")
                if not _json_whole(p)]
        leftovers = [str(p) for p in R.rglob(".*.tmp")]
        filler.unlink()
        subprocess.run(["mount", "-o", "remount,size=2g", str(mnt)], check=True)
        verdict, rows2 = _rerun_rows(env, name, R, ref, before)
        runs_again = F.rules_started(verdict["jobs"]).get("scene_run", 0)
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)
    # the message may be lost: the jobs' logs are on the full disk (a row says whether it came through)
    ok = (rc1 != 0 and not half and not leftovers and verdict["rc"] == 0 and not runs_again
          and not verdict["touched"] and verdict["equal"])
    rows = [("results folder", f"a copy of the reference sweep on a tmpfs of {size / 1e6:.1f} MB, then filled; "
                               f"removed: {', '.join(removed)}"),
            ("sweep", f"exit {rc1}; jobs: {_rerun_text(s1.jobs())}"),
            ("the error", "ENOSPC reported (`No space left on device` / `cannot write it`)" if enospc
             else "no ENOSPC message in Snakemake's output or the logs (on the full disk: lost)"),
            ("summaries cut short", ", ".join(half) or "none"),
            ("temporary files left", ", ".join(leftovers) or "none"),
            ("runs rerun the second time", str(runs_again))] + rows2
    return {"title": "3c. A disk that fills during the reductions", "ok": ok, "rows": rows,
            "notes": ["Every summary, table and plot is written whole or not at all "
                      "(postproc.file_writes: a temporary beside it, fsynced, renamed, its folder fsynced): "
                      "a full disk leaves no half file for a later step to read."]}


#: the resumed run's statistical check: seeds, and the bias it must be able to see. The
#: tiny cannon's paired differences scatter by 4.3 % (12 seeds, make faults at 92e6c12)
#: and 5.0 % (20 seeds, at 28cee6c: it saw 3.28 %, a FAIL on power); (t + z) sd / sqrt(n)
#: <= 3 % at sd 5.0 % needs 25, and 30 leaves room for a sd up to 5.7 %
RESUME_SEEDS = 30
RESUME_DETECTABLE_BIAS = 0.03


def _ready_unkilled_flow(R: Path, killed: set):
    """A running scene_run not yet killed, once it has written a whole restart file."""
    from decks.scenes.runner import last_output_mtime_ns, split_restarts
    found = {}

    def ready(s: F.Sweep) -> bool:
        for j in F.running_jobs(s.jobs()):
            if j.rule == "scene_run" and j.wildcards.startswith("run=") and j.wildcards[4:] not in killed:
                d = R / "runs" / j.wildcards[4:]
                rs = [(f, f.stat().st_mtime_ns) for f in (d / "restart").glob("flow.*.restart")]
                if rs and split_restarts(rs, last_output_mtime_ns(d))[0]:
                    found["run"] = j.wildcards[4:]
                    return True
        return False
    return ready, found


def resume_bias_stats(ref_cd: dict, resumed_cd: dict, detectable: float = RESUME_DETECTABLE_BIAS) -> dict:
    """Paired relative differences d = Cd_resumed / Cd_uninterrupted - 1 over the runs
    both hold: their mean with its 95 % interval (Student t), and the smallest bias the
    test sees at 95 % confidence and 80 % power, (t_0.975 + z_0.8) sd / sqrt(n). ``ok``:
    the interval holds zero and that smallest bias is at most ``detectable``."""
    from scipy import stats
    runs = sorted(set(ref_cd) & set(resumed_cd))
    d = [resumed_cd[r] / ref_cd[r] - 1.0 for r in runs]
    n = len(d)
    if n < 3:
        return {"n": n, "ok": False, "mean": math.nan, "lo": math.nan, "hi": math.nan, "sd": math.nan,
                "detectable": math.nan, "bitwise": False}
    mean = sum(d) / n
    sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1))
    t = float(stats.t.ppf(0.975, n - 1))
    half = t * sd / math.sqrt(n)
    mdb = (t + float(stats.norm.ppf(0.8))) * sd / math.sqrt(n)
    bitwise = all(x == 0.0 for x in d)
    return {"n": n, "mean": mean, "lo": mean - half, "hi": mean + half, "sd": sd, "detectable": mdb,
            "bitwise": bitwise, "ok": bitwise or (mean - half <= 0.0 <= mean + half and mdb <= detectable)}


def _cd_by_run(table: Path) -> dict:
    import csv
    if not table.is_file():
        return {}
    with open(table, newline="") as f:
        return {r["run"]: float(r["Cd"]) for r in csv.DictReader(f) if r.get("Cd")}


def case_resume_bias(env: Env, n_seeds: int = RESUME_SEEDS, detectable: float = RESUME_DETECTABLE_BIAS) -> dict:
    """Is a resumed run the same physics? One cannon point with ``n_seeds`` seeds, run
    uninterrupted; then the same sweep with every run SIGKILLed once mid-flow (after a
    whole restart file) and the command run again until it ends, each run resumed. The
    paired Cd differences must hold zero in their 95 % interval, with enough seeds to
    see a bias of ``detectable`` (or be bitwise)."""
    overlay = env.work / "resume_overlay.yaml"
    overlay.write_text("# make faults: one point, many seeds (the resumed run's bias)\n"
                       f"sweep: {{Fr: [4.8], alpha_c: [0.0], seeds: {list(range(1, n_seeds + 1))}}}\n")
    e2 = Env(env.work, env.checkout, env.py, env.configs + [str(overlay)], env.ranks, env.timeout_s, env.env)
    R_ref = env.work / "resume_ref" / "results"
    rc_ref = e2.sweep("resume_ref", R_ref).run(env.timeout_s * n_seeds)
    R = env.work / "resume" / "results"
    killed: set = set()
    rc, kills = None, 0
    for k in range(2 * n_seeds + 2):
        s = e2.sweep(f"resume_{k}", R).start()
        ready, found = _ready_unkilled_flow(R, killed)
        if s.wait_until(ready, env.timeout_s * n_seeds):
            s.kill()
            killed.add(found["run"])
            kills += 1
            e2.sweep(f"resume_{k}_unlock", R, ["--unlock"]).run(300)
            continue
        rc = s.wait(env.timeout_s * n_seeds)
        break
    resumed = sorted(p.parent.name for p in R.glob("runs/*/resumed_from.txt"))
    st = resume_bias_stats(_cd_by_run(R_ref / "cd_table.csv"), _cd_by_run(R / "cd_table.csv"), detectable)
    ok = rc_ref == 0 and rc == 0 and kills == n_seeds and len(resumed) == n_seeds and st["ok"]
    rows = [("sweep", f"cannon r44, Fr 4.8, dry, {n_seeds} seeds (each its own deposit)"),
            ("uninterrupted", f"exit {rc_ref}"),
            ("killed", f"{kills} runs, each once, after a whole restart file; the same command again after "
                       f"each kill (and `--unlock`); last exit {rc}"),
            ("runs resumed from a restart file", f"{len(resumed)} of {n_seeds}"),
            ("Cd resumed / uninterrupted - 1", "bitwise equal" if st["bitwise"] else
             f"mean {st['mean']:+.2%} [{st['lo']:+.2%}, {st['hi']:+.2%}] (95 %), sd {st['sd']:.2%}, n {st['n']}"),
            ("smallest bias seen (95 %, power 80 %)", f"{st['detectable']:.2%} (required: at most {detectable:.0%})")]
    return {"title": "6. Is a resumed run the same physics? (paired seeds)", "ok": ok, "rows": rows,
            "notes": ["A resumed run continues from the state its restart file holds; LIGGGHTS rebuilds its "
                      "neighbour lists and ghost atoms on reading it, so the sums run in another order and "
                      "the trajectory departs in the last digits and then, the flow being chaotic, at the "
                      "seed scatter's level. Bitwise equality is therefore not the criterion: the resumed "
                      "runs are tested for a bias, with enough seeds to see one of 3 %."]}


def _json_whole(path: Path) -> bool:
    import json
    try:
        json.loads(path.read_text())
        return True
    except (ValueError, OSError):
        return False


def run_all(src: Path, work: Path, py: str, ranks: int = 2, timeout_s: float = 1200.0,
            only=None) -> tuple[dict, list]:
    env = setup(src, work, py, ranks, timeout_s)
    cases = []
    t0 = time.time()
    lock, ref = case_reference_and_lock(env)
    cases.append(lock)
    want = set(only or ALL_CASES)
    kill_specs = [("deposit", "1a. SIGKILL during a deposit", "during the deposit (rule sample), "
                   "3 thermo rows into its LIGGGHTS run", ready_deposit),
                  ("flow", "1b. SIGKILL during a cannon's flow", "during the second cannon run (rule scene_run), "
                   "once it had written a whole restart file", ready_flow),
                  ("reduction", "1c. SIGKILL during the reductions", "as the first reduction "
                   "(rule summarize_run) started", ready_reduction)]
    for key, title, moment, ready in kill_specs:
        if key in want:
            R = env.work / key / "results"
            cases.append(case_kill(env, key, title, moment, ready(R), ref)[0])
    if "full" in want:
        cases.append(case_disk_full(env, ref))
    if "full_mid_run" in want:
        cases.append(case_disk_full_mid_run(env, ref))
    if "full_reduction" in want:
        cases.append(case_disk_full_reduction(env, ref))
    if "crash" in want:
        cases.append(case_rank_crash(env, ref))
    if "corrupt" in want:
        cases.append(case_corrupt(env, ref))
    if "resume_bias" in want:
        cases.append(case_resume_bias(env))
    meta = {"total_s": time.time() - t0, "command": env.command_text()}
    return meta, cases
