# The sweep, expanded from the config (decks/sweep.py), and the
# helpers the rules share.
import json
import sys

from decks import param_check, sweep
from postproc.run import check_postproc

# the schema (workflow/schemas/config.schema.yaml) has filled in the defaults
RESULTS = config["results"]
RANKS = int(config["ranks"])
MPI_LAUNCHER = config["mpi_launcher"]   # or srun on SLURM
# before any job starts: the scene keys of scene_defaults, samples and the
# obstacles (the scenes' own), then every sample and run through the scenes'
# own checks (decks/param_check.py); a ConfigError lists every problem
param_check.check_config(config, CONFIG_NAME)
SAMPLES, RUNS = sweep.expand(config)
param_check.check_sweep(config, SAMPLES, RUNS, CONFIG_NAME)
PY = sys.executable
# the reduction's choices are checked before any run starts (the schema checks only types)
check_postproc(config["reduction"]["postproc"])


def as_json(obj):
    """A JSON argument for the shell, single-quoted (no single quotes inside)."""
    text = json.dumps(obj, sort_keys=True)
    assert "'" not in text, "quotes in a parameter value"
    return f"'{text}'"


def run_labels(run):
    r = RUNS[run]
    labels = {k: r[k] for k in ("scene", "alpha_c", "obstacle", "seed", "speed_m_s", "thickness_m")}
    labels["Fr_target"] = r["Fr"]
    return labels
