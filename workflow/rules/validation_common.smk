# The validation's config and the helpers its rules share (workflow/rules/validation.smk).
# Its own config: config/validation.yaml (or --config validation_config=FILE),
# checked before any job starts (config/README.md): its keys (the nearest known
# ones named), the schema's types and ranges (its defaults filled in), and the
# scene keys of its overrides against the scenes' own (pipeline/param_check.py).
import os
import shlex
from pathlib import Path

from snakemake.utils import validate as _vvalidate

from pipeline import param_check as _vcheck
from postproc.options import check_postproc
from pipeline.validation import specs as vspecs

VCONFIG_FILE = config["validation_config"]
VCONF = config_yaml.load(VCONFIG_FILE, "validation config")  # strict: file and line of a YAML mistake
_vcheck.check_keys(VCONF, f"{workflow.basedir}/workflow/schemas/validation.schema.yaml", VCONFIG_FILE)
_vvalidate(VCONF, "../schemas/validation.schema.yaml")
_vcheck.check_validation(VCONF, VCONFIG_FILE)

VSAMPLES, VRUNS = vspecs.expand(VCONF)
# the schema has filled in the defaults (workdir: none, it follows results)
VRES = VCONF["results"]
VWORK = VCONF.get("workdir", f"{VRES}/validation")
config_paths.check_output_dirs({"workdir": VWORK}, VCONFIG_FILE)
VRANKS = int(VCONF["ranks"])
VLOCK = VCONF["cpu_lock"] or ""
VREF = VCONF["reference"]
VFLOCK = f"flock {shlex.quote(VLOCK)} " if VLOCK else ""  # a command prefix: quoted here, not by the rule
VFULL_RANKS = int((VCONF.get("full_flume") or {}).get("full_ranks", 2))
# full-size variants that reach one of the study's inputs by a departure: the
# full-flume table lists those that have been run (hours each: not required)
VDEPARTURES = [f"{VWORK}/runs/flume_full_{v}/result.json"
               for v in (VCONF.get("full_flume") or {}).get("departures", [])]

# results/validation.md: the table of the short runs, then the other sections
# that have been made (their targets are run on request), in this order
VSECTIONS = [f"{VRES}/{name}.md" for name in (
    "validation_full_flume", "flume_history", "flume_sensitivity", "flume_scatter", "speed_vs_error",
    "stability")]


def vreport_sections(wildcards):
    """The report's sections: the short runs' table, and each other section
    already made (gathered as they are: ancient, so that gathering them asks
    for no rerun of the hours-long runs behind them)."""
    return [f"{VRES}/validation_table.md"] + [ancient(s) for s in VSECTIONS if os.path.exists(s)]


def vsize_sample(sample):
    return cluster.run_size("deposit", VSAMPLES[sample]["overrides"])


def vsize_run(run):
    """The run's size for the scheduler (pipeline/cluster.py), as the sweep's runs."""
    r = VRUNS[run]
    s = r.get("sample")
    dep = VSAMPLES[s]["overrides"] if s else None
    try:
        return cluster.run_size(r["scene"], r.get("overrides"), dep)
    except ValueError:
        # a run meant to be refused by its own step check (the stability cases): sized
        # at the safe step, so the DAG builds and the run fails with its own message
        ov = {k: v for k, v in (r.get("overrides") or {}).items() if k not in ("time_step", "time_step_fraction")}
        return cluster.run_size(r["scene"], ov, dep)


def vrun_json(name):
    return as_json(VRUNS[name])


def vrun_sample(w):
    s = VRUNS[w.run].get("sample")
    return [f"{VWORK}/samples/{s}/sample.data"] if s else []


def vsample_arg(w):
    s = vrun_sample(w)
    return ["--sample", s[0]] if s else []  # tokens: the rule quotes each


def vpostproc_dict(run):
    r = VRUNS[run]
    pp = dict(VCONF["postproc"])
    if r["group"] in ("flume", "flume_sensitivity", "flume_replica"):
        pp.update((VCONF.get("full_flume") or {}).get("postproc", {}))
    if r["group"] == "sve":
        pp.update((VCONF.get("speed_vs_error") or {}).get("postproc", {}))
    return pp


def vpostproc_of(run):
    return as_json(vpostproc_dict(run))


def vflume_variant_json(w):
    # the variant starts from the full-size run's fill, unless it changes the fill
    spec = dict(VRUNS[f"flume_full_{w.variant}"])
    if spec["own_fill"]:
        return as_json(spec)
    spec["overrides"] = {**spec["overrides"],
                         "fill": {**spec["overrides"].get("fill", {}),
                                  "from_data": f"{VWORK}/runs/flume_full/fill.data"}}
    return as_json(spec)


def vresults(group):
    return [f"{VWORK}/runs/{r}/result.json" for r in vspecs.runs_of(VRUNS, group)]


def varchived_full_runs(wildcards):
    """Earlier full-size runs kept in the archive: a variant run from one of
    them is compared with it (the first of which it is a one-change comparison)."""
    return sorted(str(p) for p in Path(VWORK, "archive").glob("flume_full*/result.json"))


# a bad D_c rule or station window is refused when the DAG is built, not after an hour-long run
for _run in VRUNS:
    check_postproc(vpostproc_dict(_run))
