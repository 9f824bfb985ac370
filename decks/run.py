"""Run a rendered deck with the project's LIGGGHTS launcher (bin/liggghts).

``np > 1`` runs under ``mpirun``; as root, Open MPI needs its
allow-run-as-root variables, which are set here (and only then).
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent
LAUNCHER = PROJECT_ROOT / "bin" / "liggghts"


class LiggghtsError(RuntimeError):
    """LIGGGHTS stopped with an error; the message is LIGGGHTS' own ERROR line."""


@dataclass
class RunResult:
    workdir: Path
    log: str
    loop_time_s: float | None
    nprocs: int


def mpi_env(env: dict | None = None) -> dict:
    env = dict(os.environ if env is None else env)
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def command(deck: Path, np: int = 1, mpirun: str | None = None) -> list[str]:
    """The command line of a run: bin/liggghts, under ``mpirun`` (Open MPI,
    the default; env LIGGGHTS_MPI_LAUNCHER) or ``srun`` when np > 1."""
    base = [str(LAUNCHER), "-in", str(deck), "-echo", "none", "-log", "log.liggghts"]
    if np <= 1:
        return base
    mpirun = mpirun or os.environ.get("LIGGGHTS_MPI_LAUNCHER", "mpirun")
    exe = shutil.which(mpirun) or mpirun
    if os.path.basename(mpirun) == "srun":
        return [exe, "-n", str(np), *base]
    return [exe, "-np", str(np), "--oversubscribe", "--bind-to", "none", *base]


_loop_re = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs", re.M)
_err_re = re.compile(r"^(ERROR.*)$", re.M)


def run_deck(deck_text: str, workdir: str | Path, np: int = 1, timeout_s: float | None = None,
             deck_name: str = "in.deck", mpirun: str | None = None) -> RunResult:
    """Write ``deck_text`` to ``workdir/deck_name`` and run it there.

    Raises :class:`LiggghtsError` with LIGGGHTS' ERROR line when the run fails.
    """
    workdir = Path(workdir).resolve()      # LIGGGHTS runs inside workdir
    workdir.mkdir(parents=True, exist_ok=True)
    deck = workdir / deck_name
    deck.write_text(deck_text)
    proc = run_tree(command(deck, np, mpirun), workdir, timeout_s)
    out = proc.stdout + proc.stderr
    (workdir / "stdout.txt").write_text(out)
    log_file = workdir / "log.liggghts"
    log_text = log_file.read_text(errors="replace") if log_file.exists() else ""
    errors = _err_re.findall(out) or _err_re.findall(log_text)
    if proc.returncode != 0 or errors:
        if errors:
            msg = errors[0]
        else:  # no ERROR line: show the end of LIGGGHTS' own log, not MPI's banner
            tail = [l for l in log_text.strip().splitlines()[-3:]] or out.strip().splitlines()[-3:]
            msg = f"exit code {proc.returncode}; log ends with: " + " | ".join(tail)
        raise LiggghtsError(f"{deck}: {msg}")
    loops = _loop_re.findall(out)
    loop = sum(float(t) for t, _ in loops) if loops else None
    return RunResult(workdir, out, loop, np)


def run_tree(argv: list, cwd: Path, timeout_s: float | None) -> subprocess.CompletedProcess:
    """subprocess.run whose whole tree is killed, and waited for, when the
    time is up or the caller is interrupted: mpirun's ranks sit in process
    groups of their own and would outlive a kill of mpirun alone, writing
    into the run folder while the next try resumes there (decks.procs).
    mpirun stays in the caller's process group, so a signal to that group
    (Snakemake stopping a job) reaches it, and it passes it to the ranks. A run
    that fails (a rank crashed) returns once no rank runs in ``cwd`` any more
    (:func:`decks.procs.reap_ranks`)."""
    from .procs import kill_tree, reap_ranks, wait_gone
    with subprocess.Popen(argv, cwd=cwd, env=mpi_env(), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, errors="replace") as proc:
        try:
            stdout, stderr = proc.communicate(timeout=timeout_s)
        except BaseException:               # the time is up, Ctrl-C, a signal turned exception
            wait_gone(kill_tree(proc.pid))
            proc.communicate()
            raise
    if proc.returncode != 0:
        reap_ranks(cwd)
    return subprocess.CompletedProcess(argv, proc.returncode, stdout, stderr)


#: the Python packages whose versions a run's provenance records
PROVENANCE_PACKAGES = ("numpy", "pandas", "scipy", "matplotlib", "PyYAML", "Jinja2", "numpy-stl",
                       "snakemake", "jsonschema")


def software_versions() -> dict:
    """Python, the pipeline's Python packages and Open MPI, as installed (for
    provenance.json; LIGGGHTS' own line is :func:`liggghts_version`)."""
    import platform
    from importlib import metadata
    pkgs = {}
    for name in PROVENANCE_PACKAGES:
        try:
            pkgs[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pkgs[name] = None
    try:
        out = subprocess.run(["mpirun", "--version"], capture_output=True, text=True, timeout=30,
                             env=mpi_env())
        mpi = (out.stdout or out.stderr).strip().splitlines()[0]
    except (OSError, subprocess.SubprocessError, IndexError):
        mpi = "unknown"
    return {"python": platform.python_version(), "mpi": mpi, "packages": pkgs}


def liggghts_version() -> str:
    """Version line of the LIGGGHTS binary the launcher runs."""
    proc = subprocess.run([str(LAUNCHER), "-in", "/dev/null", "-log", "none", "-echo", "none"],
                          capture_output=True, text=True, env=mpi_env(), cwd="/tmp", timeout=60)
    m = re.search(r"LIGGGHTS \(([^)]*)\)", proc.stdout + proc.stderr)
    return m.group(1) if m else "unknown"
