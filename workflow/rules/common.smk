# The sweep, expanded from the config (workflow/scripts/sweep.py), and the
# helpers the rules share.
import json
import sys

sys.path.insert(0, str(workflow.basedir / "workflow" / "scripts") if hasattr(workflow.basedir, "__truediv__")
                else f"{workflow.basedir}/workflow/scripts")
import sweep  # noqa: E402
from postproc.run import check_postproc  # noqa: E402

RESULTS = config.get("results", "results")
RANKS = int(config.get("ranks", 2))
MPI_LAUNCHER = config.get("mpi_launcher", "mpirun")   # or srun on SLURM
SAMPLES, RUNS = sweep.expand(config)
PY = sys.executable
# the reduction's choices are checked before any run starts (the schema checks only types)
check_postproc(config.get("reduction", {}).get("postproc", {}))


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
