"""Fake SLURM commands for tests/test_pipeline_slurm.py: the commands the
SLURM executor plugin (snakemake-executor-plugin-slurm 2.x and its jobstep
plugin) calls, each recording its arguments to ``$FAKE_SLURM_DIR/calls.jsonl``
and doing what the plugin needs of it on one machine:

- ``sbatch --parsable ... --wrap=CMD``: prints a job id (what ``--parsable``
  prints), then runs CMD with ``sh -c`` in the background in its ``-D``
  folder, its output to ``--output`` (``%j`` = the id), with the SLURM_*
  variables a job sees; its state goes PENDING -> RUNNING -> COMPLETED or
  FAILED in ``$FAKE_SLURM_DIR/jobs/<id>.json`` (with FAKE_SLURM_WAIT=1,
  sbatch answers once the job has finished);
- ``sacct ... --format=JobIdRaw,State --name NAME`` and ``squeue
  --format=%i|%T --name NAME``: ``<id>|<state>`` per job of that name; other
  sacct queries (a failed step's reason, a node list) answer blank / localhost;
- ``scancel ID...``: kills the jobs' process groups (state CANCELLED);
- ``srun [options] CMD``: runs CMD, under ``mpirun -np N`` when it asks for
  N > 1 tasks (one machine stands for the allocation);
- ``sacctmgr`` / ``sshare``: the accounts in $FAKE_SLURM_ACCOUNTS (default
  ``your_account``, the profile's placeholder); ``sinfo``: nothing, found;
  ``scontrol show config``: MinJobAge and MaxArraySize.

Shims named after each command call ``python fake_slurm.py <command> ARGS``
(tests/test_pipeline_slurm.py writes them).
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

STATE = Path(os.environ.get("FAKE_SLURM_DIR", "/tmp/fake_slurm"))
JOBS = STATE / "jobs"

# sbatch / srun options that take their value as the next word
_VALUED = {"--job-name", "--output", "--error", "--comment", "-A", "--account", "-p", "--partition",
           "-t", "--time", "--mem", "--mem-per-cpu", "-D", "--chdir", "-C", "--constraint", "--clusters",
           "-n", "--ntasks", "-N", "--nodes", "-c", "--cpus-per-task", "-J", "--jobid", "--gres",
           "--name", "--format", "-o", "-j", "--starttime", "--endtime", "--states"}
_SHORT = ("-n", "-N", "-c", "-J", "-A", "-p", "-t", "-D", "-C")


def record(cmd: str, argv: list[str], **extra) -> None:
    STATE.mkdir(parents=True, exist_ok=True)
    with open(STATE / "calls.jsonl", "a") as f:
        f.write(json.dumps({"cmd": cmd, "argv": argv, "time": time.time(), **extra}) + "\n")


def parse_options(argv: list[str], stop_at_command: bool = False, flags=()) -> tuple[dict, list[str]]:
    """{option: value (True for a flag)} and the words after the options
    (srun: the command; sbatch: a script path, if any); ``flags``: options
    that take no value in this command (sacct's -n)."""
    opts: dict = {}
    i = 0
    while i < len(argv):
        a = argv[i]
        if not a.startswith("-") or a == "-":
            if stop_at_command:
                return opts, argv[i:]
            opts.setdefault("_args", []).append(a)
            i += 1
            continue
        if a.startswith("--") and "=" in a:
            k, v = a.split("=", 1)
            opts[k] = v
        elif a in flags:
            opts[a] = True
        elif a in _VALUED:
            opts[a] = argv[i + 1]
            i += 1
        elif not a.startswith("--") and a[:2] in _SHORT and len(a) > 2:   # -n1
            opts[a[:2]] = a[2:]
        else:
            opts[a] = True
        i += 1
    return opts, opts.pop("_args", [])


def _write_job(job: dict) -> None:
    tmp = JOBS / f".{job['id']}.json"
    tmp.write_text(json.dumps(job))
    tmp.replace(JOBS / f"{job['id']}.json")


def _jobs() -> list[dict]:
    out = []
    for f in sorted(JOBS.glob("*.json"), key=lambda p: int(p.stem)) if JOBS.is_dir() else []:
        try:
            out.append(json.loads(f.read_text()))
        except (OSError, ValueError):
            pass
    return out


def _next_id() -> str:
    import fcntl
    JOBS.mkdir(parents=True, exist_ok=True)
    with open(STATE / "next_id", "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        f.seek(0)
        n = int(f.read().strip() or 1000) + 1
        f.seek(0)
        f.truncate()
        f.write(str(n))
    return str(n)


def sbatch(argv: list[str]) -> int:
    opts, _ = parse_options(argv)
    record("sbatch", argv, options=opts)
    wrap = opts.get("--wrap")
    if not wrap:
        print("sbatch: error: fake sbatch runs --wrap jobs only", file=sys.stderr)
        return 1
    jid = _next_id()
    job = {"id": jid, "name": opts.get("--job-name", "sbatch"), "state": "PENDING", "options": opts,
           "workdir": opts.get("-D") or os.getcwd(),
           "output": str(opts.get("--output", "slurm-%j.out")).replace("%j", jid)}
    _write_job(job)
    # a process group of its own (scancel kills it), in the caller's session: a new
    # session is a new scheduler autogroup, whose LIGGGHTS ranks would get one core
    # between them beside a busy test at any nice (tests/conftest.py LIGHT_NICENESS)
    runner = subprocess.Popen([sys.executable, __file__, "_run_job", jid], preexec_fn=os.setpgrp,
                              stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if os.environ.get("FAKE_SLURM_WAIT") == "1":
        # the job done before sbatch answers: the plugin's first status check
        # finds it finished (its interval grows by 10 s a check otherwise)
        runner.wait()
    print(jid)          # --parsable: the id alone
    return 0


def _run_job(jid: str) -> int:
    job = json.loads((JOBS / f"{jid}.json").read_text())
    o = job["options"]
    env = dict(os.environ, SLURM_JOB_ID=jid, SLURM_JOBID=jid, SLURM_JOB_NAME=job["name"],
               SLURM_NTASKS=str(o.get("--ntasks", 1)), SLURM_CPUS_PER_TASK=str(o.get("--cpus-per-task", 1)),
               SLURM_JOB_NUM_NODES=str(o.get("--nodes", 1)), SLURM_SUBMIT_DIR=job["workdir"],
               SLURM_CLUSTER_NAME="fake")
    Path(job["output"]).parent.mkdir(parents=True, exist_ok=True)
    with open(job["output"], "w") as out:
        proc = subprocess.Popen(["sh", "-c", o["--wrap"]], cwd=job["workdir"], env=env, stdout=out,
                                stderr=subprocess.STDOUT)
        job.update(state="RUNNING", pid=proc.pid, pgid=os.getpgid(0))
        _write_job(job)
        rc = proc.wait()
    job = json.loads((JOBS / f"{jid}.json").read_text())
    if job["state"] != "CANCELLED":
        job.update(state="COMPLETED" if rc == 0 else "FAILED", rc=rc)
        _write_job(job)
    return 0


def _listing(name: str | None) -> None:
    for job in _jobs():
        if name is None or job["name"] == name:
            print(f"{job['id']}|{job['state']}")


def sacct(argv: list[str]) -> int:
    opts, _ = parse_options(argv, flags=("-n",))
    record("sacct", argv, options=opts)
    fmt = str(opts.get("--format", opts.get("-o", "")))
    if "State" in fmt and "JobIdRaw" in fmt:
        _listing(opts.get("--name"))
    elif "nodelist" in fmt.lower():
        print("localhost")
    return 0            # a failed step's reason, an account: blank


def squeue(argv: list[str]) -> int:
    opts, _ = parse_options(argv)
    record("squeue", argv, options=opts)
    _listing(opts.get("--name"))
    return 0


def scancel(argv: list[str]) -> int:
    opts, ids = parse_options(argv)
    record("scancel", argv, options=opts)
    for jid in ids:
        f = JOBS / f"{jid}.json"
        if not f.exists():
            continue
        job = json.loads(f.read_text())
        if job.get("pgid") and job["state"] in ("PENDING", "RUNNING"):
            try:
                os.killpg(job["pgid"], signal.SIGTERM)
            except ProcessLookupError:
                pass
        job["state"] = "CANCELLED"
        _write_job(job)
    return 0


def srun(argv: list[str]) -> int:
    opts, command = parse_options(argv, stop_at_command=True)
    record("srun", argv, options=opts, command=command, job=os.environ.get("SLURM_JOB_ID"))
    if not command:
        print("srun: error: no command", file=sys.stderr)
        return 1
    n = int(opts.get("-n", opts.get("--ntasks", 1)))
    env = dict(os.environ)
    if n > 1:
        command = ["mpirun", "-np", str(n), "--oversubscribe", "--bind-to", "none", *command]
        # this machine is the allocation: Open MPI would otherwise ask SLURM for its nodes
        env = {k: v for k, v in env.items() if not k.startswith("SLURM_")}
    os.execvpe(command[0], command, env)


def accounts(name: str, argv: list[str]) -> int:
    record(name, argv)
    print("\n".join(os.environ.get("FAKE_SLURM_ACCOUNTS", "your_account").split(",")))
    return 0


def scontrol(argv: list[str]) -> int:
    record("scontrol", argv)
    if argv[:2] == ["show", "config"]:
        print("MaxArraySize            = 1001\nMinJobAge               = 300 sec")
    return 0


def main(argv: list[str]) -> int:
    cmd, args = argv[0], argv[1:]
    if cmd == "_run_job":
        return _run_job(args[0])
    if cmd in ("sacctmgr", "sshare"):
        return accounts(cmd, args)
    if cmd == "sinfo":
        record("sinfo", args)
        return 0
    handlers = {"sbatch": sbatch, "sacct": sacct, "squeue": squeue, "scancel": scancel, "srun": srun,
                "scontrol": scontrol}
    if cmd not in handlers:
        print(f"fake_slurm: unknown command {cmd!r}", file=sys.stderr)
        return 2
    return handlers[cmd](args)


COMMANDS = ("sbatch", "sacct", "squeue", "scancel", "srun", "sinfo", "sacctmgr", "sshare", "scontrol")


def write_shims(bin_dir: Path) -> None:
    """One executable per fake command in ``bin_dir`` (put it first on PATH)."""
    bin_dir.mkdir(parents=True, exist_ok=True)
    for name in COMMANDS:
        shim = bin_dir / name
        shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" "{Path(__file__).resolve()}" {name} "$@"\n')
        shim.chmod(0o755)


def jobs(state_dir: Path) -> list[dict]:
    """The jobs sbatch took, with their last state."""
    return [json.loads(f.read_text()) for f in sorted((Path(state_dir) / "jobs").glob("[0-9]*.json"))]


def calls(state_dir: Path, cmd: str | None = None) -> list[dict]:
    """The recorded calls (of ``cmd`` only, if given), in order."""
    f = Path(state_dir) / "calls.jsonl"
    rows = [json.loads(line) for line in f.read_text().splitlines()] if f.exists() else []
    return [r for r in rows if cmd is None or r["cmd"] == cmd]


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
