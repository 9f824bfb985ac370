# The sweep, expanded from the config (pipeline/sweep.py), and the
# helpers the rules share.
import json
import os
import re
import sys

from pipeline import cluster
from pipeline import config_paths, param_check, results_lock, sweep
from pipeline.record_keys import code_fingerprint
from postproc.options import check_postproc

# the schema (workflow/schemas/config.schema.yaml) has filled in the defaults
RESULTS = config["results"]
# a folder the pipeline can write, before any job (pipeline/config_paths.py): an empty
# path would send every sample and run to the filesystem's root
config_paths.check_output_dirs({"results": RESULTS}, CONFIG_NAME)


# One sweep per results folder, from any checkout or user (pipeline/results_lock.py):
# taken before the first job, held by this Snakemake process until it ends
# (cluster jobs run with --no-hooks and take none). A dry run takes nothing.
onstart:
    results_lock.acquire(RESULTS, checkout=workflow.basedir)
RANKS = int(config["ranks"])
MPI_LAUNCHER = config["mpi_launcher"]   # or srun on SLURM
# before any job starts: the scene keys of scene_defaults, samples and the
# obstacles (the scenes' own), then every sample and run through the scenes'
# own checks (pipeline/param_check.py); a ConfigError lists every problem
param_check.check_config(config, CONFIG_NAME)
SAMPLES, RUNS = sweep.expand(config)
param_check.check_sweep(config, SAMPLES, RUNS, CONFIG_NAME)
PY = sys.executable
# What a LIGGGHTS job (rules sample, scene_run) asks a scheduler for
# (docs/decisions/0027-cluster-resources.md): `tasks` = RANKS MPI ranks of
# `cpus_per_task` 1 (each rank is one single-threaded process), a wall time
# (`runtime`, minutes, doubled on a retry) and `mem_mb` from the run's size
# (pipeline/cluster.py). `threads` stays RANKS: the cores a run occupies, which is
# what a local `--cores N` schedules by. One rank runs without a launcher
# (decks.run.command), so it is no MPI job (the SLURM plugin refuses mpi with 1 task).
# A run or sample may carry its own `ranks` (a target's config: config/parametric.yaml).


def run_ranks(run):
    """A run's MPI ranks: its own (a target config's, e.g. config/parametric.yaml), else RANKS."""
    return int(RUNS[run].get("ranks", RANKS))


def sample_ranks(sample):
    return int(SAMPLES[sample].get("ranks", RANKS))


def mpi_resource(ranks):
    return MPI_LAUNCHER if ranks > 1 else None


def sample_size(sample):
    return cluster.run_size("deposit", SAMPLES[sample]["overrides"])


def scene_size(run):
    r = RUNS[run]
    return cluster.run_size(r["scene"], r["overrides"], SAMPLES[r["sample"]]["overrides"])


# the reduction's choices are checked before any run starts (the schema checks only types)
check_postproc(config["reduction"]["postproc"])


def as_json(obj):
    """A parameter as one JSON text (keys sorted). The rules' shell lines quote it
    ({params.x:q}, shlex.quote) like every other value that reaches a shell, so
    no character a config holds is ever executed (tests/test_shell_quoting.py)."""
    return json.dumps(obj, sort_keys=True)


def run_labels(run):
    r = RUNS[run]
    labels = {k: r[k] for k in ("scene", "alpha_c", "obstacle", "seed", "speed_m_s", "thickness_m")}
    labels["Fr_target"] = r["Fr"]
    return labels


def record_spec(w):
    """What a committed run record keeps of the sweep's run (rules atlas_record,
    parametric_record, choice_record: workflow/scripts/atlas.py record --spec)."""
    r = RUNS[w.run]
    return as_json({"run": w.run, **{k: r[k] for k in ("scene", "obstacle", "alpha_c", "seed", "Fr", "sample",
                                                       "overrides")}})


def runs_to_record(ids, rec_dir, force_flag):
    """(keys, run ids to do, their wildcard regex) of the committed run records
    under ``rec_dir``: ``keys[run]`` is each run's record key
    (pipeline.atlas_runs.record_key: scene, overrides, deposit, reduction); a
    run is to do when its record is missing or has another key, or when the
    config flag ``force_flag`` is set (all). The regex matches none when there
    are none."""
    from pipeline.record_keys import committed_key, record_key
    keys = {rid: record_key(RUNS[rid], SAMPLES[RUNS[rid]["sample"]], RUNS[rid]["reduction"]) for rid in ids}
    force = str(config.get(force_flag, False)).lower() in ("1", "true", "yes")
    todo = sorted(r for r, k in keys.items() if force or committed_key(f"{rec_dir}/{r}.json") != k)
    for r in todo:
        if not force and os.path.isfile(f"{rec_dir}/{r}.json"):
            _mark_stale(r, keys[r], f"{rec_dir}/{r}.json")
    return keys, todo, "|".join(re.escape(r) for r in todo) or "(?!)"


#: run id -> its key file, for a committed record whose key is not the run's
STALE_KEYS = {}


def _mark_stale(run, key, record):
    """A record that exists with another key is stale, but Snakemake sees only that
    the file exists (a fresh clone has no job metadata to compare parameters
    with): its record rule gets an input that is newer than the record, the
    run's current key written under RESULTS/record_keys/ (scratch), so the record
    is made again, with the run it needs."""
    path = f"{RESULTS}/record_keys/{run}.key"
    os.makedirs(os.path.dirname(path), exist_ok=True)
    try:
        with open(path) as f:
            same = f.read() == key
    except OSError:
        same = False
    if not same:
        with open(path, "w") as f:
            f.write(key)
    if os.path.getmtime(path) <= os.path.getmtime(record):
        # a record put back (git checkout) after its key file was written is newer
        # than it: the key file must stay the newer, or the stale record stays
        t = os.path.getmtime(record) + 1.0
        os.utime(path, (t, t))
    STALE_KEYS[run] = path


def stale_key(w):
    """The record rules' input that makes a stale record again (:func:`_mark_stale`)."""
    return [STALE_KEYS[w.run]] if w.run in STALE_KEYS else []
