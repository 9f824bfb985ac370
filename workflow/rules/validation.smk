# Validation against the reference study and the experiments, speed against
# error of the fidelity knobs, and stability on hard cases.
# Its own config: config/validation.yaml (or --config validation_config=FILE).
#   snakemake --cores 2 validation              results/validation.csv, validation.md
#   snakemake --cores 2 speed_vs_error          results/speed_vs_error.csv + plot
#   snakemake --cores 2 stability               results/stability.csv
#   snakemake --cores 2 full_flume_validation   the full-size flume (hours; ranks = min(full_ranks, cores))
#   snakemake --cores 2 full_flume_sensitivity  variants of it from its fill (full_flume.sensitivity)
#   snakemake --cores 2 flume_history           its flow at the experiments' stations through the run
#   snakemake --cores 2 flume_scatter           the reduced flume with other seeds: run-to-run scatter
# Every LIGGGHTS run holds the CPU lock (cpu_lock, fcntl) while it runs.
import yaml as _vyaml
from pathlib import Path

from snakemake.utils import validate as _vvalidate
from decks import param_check as _vcheck  # noqa: E402

VCONFIG_FILE = config["validation_config"]
VCONF = _vyaml.safe_load(open(VCONFIG_FILE))
# checked before any job starts (config/README.md): its keys (the nearest known
# ones named), the schema's types and ranges (its defaults filled in), and the
# scene keys of its overrides against the scenes' own (decks/param_check.py)
_vcheck.check_keys(VCONF, f"{workflow.basedir}/workflow/schemas/validation.schema.yaml", VCONFIG_FILE)
_vvalidate(VCONF, "../schemas/validation.schema.yaml")
_vcheck.check_validation(VCONF, VCONFIG_FILE)
import validate_specs  # noqa: E402  (workflow/scripts is on sys.path: common.smk)
from postproc.run import check_postproc  # noqa: E402

VSAMPLES, VRUNS = validate_specs.expand(VCONF)
# the schema has filled in the defaults (workdir: none, it follows results)
VRES = VCONF["results"]
VWORK = VCONF.get("workdir", f"{VRES}/validation")
VRANKS = int(VCONF["ranks"])
VLOCK = VCONF["cpu_lock"] or ""
VREF = VCONF["reference"]
VFLOCK = f"flock {VLOCK} " if VLOCK else ""


# results/validation.md: its sections in this order, those that exist
VSECTIONS = " ".join(f"{VRES}/{name}.md" for name in (
    "validation_table", "flume_history", "flume_sensitivity", "flume_scatter", "speed_vs_error", "stability"))
VREPORT = f"{PY} workflow/scripts/validate_report.py {VRES}/validation.md {VSECTIONS}"


def _vrun_json(name):
    return as_json(VRUNS[name])


def _vrun_sample(w):
    s = VRUNS[w.run].get("sample")
    return [f"{VWORK}/samples/{s}/sample.data"] if s else []


def _vpostproc(w):
    return _vpostproc_of(w.run)


def _vpostproc_of(run):
    return as_json(_vpostproc_dict(run))


def _vpostproc_dict(run):
    r = VRUNS[run]
    pp = dict(VCONF["postproc"])
    if r["group"] in ("flume", "flume_sensitivity", "flume_replica"):
        pp.update((VCONF.get("full_flume") or {}).get("postproc", {}))
    if r["group"] == "sve":
        pp.update((VCONF.get("speed_vs_error") or {}).get("postproc", {}))
    return pp


# a bad D_c rule or station window is refused when the DAG is built, not after an hour-long run
for _run in VRUNS:
    check_postproc(_vpostproc_dict(_run))


rule vsample:
    output:
        sample=f"{VWORK}/samples/{{sample}}/sample.data",
        desc=f"{VWORK}/samples/{{sample}}/sample.yaml",
    params:
        overrides=lambda w: as_json(VSAMPLES[w.sample]["overrides"]),
        outdir=lambda w: f"{VWORK}/samples/{w.sample}",
    threads: VRANKS
    log:
        f"{VWORK}/logs/sample_{{sample}}.log",
    shell:
        "{VFLOCK}{PY} workflow/scripts/run_scene.py deposit {params.outdir} --np {threads} "
        "--overrides {params.overrides} > {log} 2>&1"


rule vrun:
    input:
        _vrun_sample,
    output:
        f"{VWORK}/runs/{{run}}/result.json",
    wildcard_constraints:
        run="(cannon|sve|stab)_[A-Za-z0-9_]+|flume_reduced(_seed_[0-9]+)?",
    params:
        spec=lambda w: _vrun_json(w.run),
        sample=lambda w: ("--sample " + _vrun_sample(w)[0]) if _vrun_sample(w) else "",
        outdir=lambda w: f"{VWORK}/runs/{w.run}",
        postproc=_vpostproc,
        instrument=lambda w: "--instrument" if VRUNS[w.run]["group"] == "stability" else "",
    threads: VRANKS
    log:
        f"{VWORK}/logs/run_{{run}}.log",
    shell:
        "{PY} workflow/scripts/validate_run.py {params.spec} {params.outdir} {params.sample} "
        "--np {threads} --lock '{VLOCK}' --postproc {params.postproc} {params.instrument} > {log} 2>&1"


VFULL_RANKS = int((VCONF.get("full_flume") or {}).get("full_ranks", 2))


# The full-size flume: no CPU lock (a run of hours must not hold the shared
# lock), started only on request; a killed run resumes from its restarts.
rule vrun_flume_full:
    output:
        f"{VWORK}/runs/flume_full/result.json",
    params:
        spec=lambda w: _vrun_json("flume_full"),
        outdir=f"{VWORK}/runs/flume_full",
        postproc=lambda w: _vpostproc_of("flume_full"),
    # MPI ranks = threads: capped by --cores, changed with --set-threads vrun_flume_full=N;
    # not a param, so a finished run is not redone for another rank count (same deck hash)
    threads: VFULL_RANKS
    log:
        f"{VWORK}/logs/run_flume_full.log",
    shell:
        "{PY} workflow/scripts/validate_run.py {params.spec} {params.outdir} --np {threads} "
        "--lock '' --postproc {params.postproc} > {log} 2>&1"


def _vflume_variant_json(w):
    # the variant starts from the full-size run's fill, unless it changes the fill
    spec = dict(VRUNS[f"flume_full_{w.variant}"])
    if spec["own_fill"]:
        return as_json(spec)
    spec["overrides"] = {**spec["overrides"],
                         "fill": {**spec["overrides"].get("fill", {}),
                                  "from_data": f"{VWORK}/runs/flume_full/fill.data"}}
    return as_json(spec)


rule vrun_flume_variant:
    input:
        # the base's fill, unless the variant deposits its own
        lambda w: [] if VRUNS[f"flume_full_{w.variant}"]["own_fill"] else [f"{VWORK}/runs/flume_full/result.json"],
    output:
        f"{VWORK}/runs/flume_full_{{variant}}/result.json",
    params:
        spec=_vflume_variant_json,
        outdir=lambda w: f"{VWORK}/runs/flume_full_{w.variant}",
        postproc=lambda w: _vpostproc_of(f"flume_full_{w.variant}"),
    threads: VFULL_RANKS
    log:
        f"{VWORK}/logs/run_flume_full_{{variant}}.log",
    shell:
        "{PY} workflow/scripts/validate_run.py {params.spec} {params.outdir} --np {threads} "
        "--lock '' --postproc {params.postproc} > {log} 2>&1"


rule full_flume_sensitivity:
    input:
        full=f"{VWORK}/runs/flume_full/result.json",
        variants=lambda w: _vresults("flume_sensitivity"),
    output:
        table=f"{VRES}/flume_sensitivity.csv",
        md=f"{VRES}/flume_sensitivity.md",
    params:
        # earlier full-size runs kept in the archive: a variant run from one of them
        # is compared with it (the first of which it is a one-change comparison)
        archived=lambda w: sorted(str(p) for p in Path(VWORK, "archive").glob("flume_full*/result.json")),
    shell:
        "{PY} workflow/scripts/validate_flume_sensitivity.py {output.table} --md {output.md} "
        "--base {input.full} {params.archived} --variants {input.variants} && "
        "{VREPORT}"


rule flume_scatter:
    input:
        base=f"{VWORK}/runs/flume_reduced/result.json",
        replicas=lambda w: _vresults("flume_replica"),
    output:
        table=f"{VRES}/flume_scatter.csv",
        md=f"{VRES}/flume_scatter.md",
    shell:
        "{PY} workflow/scripts/validate_flume_scatter.py {output.table} --md {output.md} "
        "--runs {input.base} {input.replicas} && "
        "{VREPORT}"


def _vresults(group):
    return [f"{VWORK}/runs/{r}/result.json" for r in validate_specs.runs_of(VRUNS, group)]


rule validation_table:
    input:
        cannon=_vresults("cannon"),
        flume=f"{VWORK}/runs/flume_reduced/result.json",
    output:
        table=f"{VRES}/validation.csv",
        md=f"{VRES}/validation_table.md",
        plot=f"{VRES}/plots/validation_profiles.png",
    params:
        full=f"{VWORK}/runs/flume_full/result.json",
        # long runs, so params (used when there), not inputs
        departures=[f"{VWORK}/runs/flume_full_{v}/result.json"
                    for v in (VCONF.get("full_flume") or {}).get("departures", [])],
    shell:
        "{PY} workflow/scripts/validate_table.py {output.table} --md {output.md} --plot {output.plot} "
        "--reference {VREF} --cannon {input.cannon} --flume {input.flume} --flume-full {params.full} "
        "--flume-departures {params.departures}"


rule speed_vs_error_table:
    input:
        _vresults("sve"),
    output:
        table=f"{VRES}/speed_vs_error.csv",
        md=f"{VRES}/speed_vs_error.md",
        plot=f"{VRES}/plots/speed_vs_error.png",
    shell:
        "{PY} workflow/scripts/validate_speed.py {output.table} --md {output.md} --plot {output.plot} "
        "--config {VCONFIG_FILE} --runs-dir {VWORK}/runs"


rule stability_table:
    input:
        _vresults("stability"),
    output:
        table=f"{VRES}/stability.csv",
        md=f"{VRES}/stability.md",
    shell:
        "{PY} workflow/scripts/validate_stability.py {output.table} --md {output.md} "
        "--config {VCONFIG_FILE} --results {input}"


rule validation:
    input:
        f"{VRES}/validation.csv",
        f"{VRES}/validation_table.md",
    shell:
        "{VREPORT}"


rule speed_vs_error:
    input:
        f"{VRES}/speed_vs_error.csv",
        f"{VRES}/speed_vs_error.md",
    shell:
        "{VREPORT}"


rule stability:
    input:
        f"{VRES}/stability.csv",
        f"{VRES}/stability.md",
    shell:
        "{VREPORT}"


rule flume_history:
    input:
        f"{VWORK}/runs/flume_full/result.json",
    output:
        csv=f"{VRES}/flume_history.csv",
        md=f"{VRES}/flume_history.md",
        plot=f"{VRES}/plots/flume_history.png",
    log:
        f"{VWORK}/logs/flume_history.log",
    shell:
        "{PY} workflow/scripts/validate_flume_history.py {input} "
        "--reference {VREF}/experiments_flow.csv --csv {output.csv} --md {output.md} "
        "--plot {output.plot} > {log} 2>&1"


rule full_flume_validation:
    input:
        full=f"{VWORK}/runs/flume_full/result.json",
        flume=f"{VWORK}/runs/flume_reduced/result.json",
        cannon=_vresults("cannon"),
        history=f"{VRES}/flume_history.md",
    shell:
        "{PY} workflow/scripts/validate_table.py {VRES}/validation.csv --md {VRES}/validation_table.md "
        "--plot {VRES}/plots/validation_profiles.png --reference {VREF} "
        "--cannon {input.cannon} --flume {input.flume} --flume-full {input.full} && "
        "{VREPORT}"
