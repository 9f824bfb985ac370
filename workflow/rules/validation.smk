# Validation against the reference study and the experiments, speed against
# error of the fidelity knobs, and stability on hard cases
# (config and helpers: workflow/rules/validation_common.smk; docs/validation.md).
#   snakemake --cores 2 validation              results/validation.csv, validation_table.md, validation.md
#   snakemake --cores 2 speed_vs_error          results/speed_vs_error.csv, .md + plot
#   snakemake --cores 2 stability               results/stability.csv, .md
#   snakemake --cores 2 full_flume_validation   the full-size flume (hours; ranks = min(full_ranks, cores)):
#                                               results/validation_full_flume.csv, .md
#   snakemake --cores 2 full_flume_sensitivity  variants of it from its fill (full_flume.sensitivity)
#   snakemake --cores 2 flume_history           its flow at the experiments' stations through the run
#   snakemake --cores 2 flume_scatter           the reduced flume with other seeds: run-to-run scatter
# Each file is written by one rule; results/validation.md (rule validation_report,
# part of the validation target) gathers the sections made so far.
# Every LIGGGHTS run holds the CPU lock (cpu_lock, fcntl) while it runs.
include: "validation_common.smk"


rule vsample:
    output:
        sample=f"{VWORK}/samples/{{sample}}/sample.data",
        desc=f"{VWORK}/samples/{{sample}}/sample.yaml",
    params:
        overrides=lambda w: as_json(VSAMPLES[w.sample]["overrides"]),
        outdir=lambda w, output: os.path.dirname(output.sample),
    threads: VRANKS
    resources:
        mpi=mpi_resource(VRANKS),
        tasks=VRANKS,
        cpus_per_task=1,
        runtime=lambda w, attempt: cluster.runtime_min(vsize_sample(w.sample), VRANKS, attempt),
        mem_mb=lambda w: cluster.mem_mb(vsize_sample(w.sample), VRANKS),
    log:
        f"{VWORK}/logs/sample_{{sample}}.log",
    shell:
        "{VFLOCK}{PY:q} workflow/scripts/run_scene.py deposit {params.outdir:q} --np {threads} "
        "--overrides {params.overrides:q} > {log:q} 2>&1"


rule vrun:
    input:
        vrun_sample,
    output:
        f"{VWORK}/runs/{{run}}/result.json",
    wildcard_constraints:
        run="(cannon|sve|stab)_[A-Za-z0-9_]+|flume_reduced(_seed_[0-9]+)?",
    params:
        spec=lambda w: vrun_json(w.run),
        sample=vsample_arg,
        outdir=lambda w, output: os.path.dirname(output[0]),
        postproc=lambda w: vpostproc_of(w.run),
        instrument=lambda w: ["--instrument"] if VRUNS[w.run]["group"] == "stability" else [],
    threads: VRANKS
    resources:
        mpi=mpi_resource(VRANKS),
        tasks=VRANKS,
        cpus_per_task=1,
        runtime=lambda w, attempt: cluster.runtime_min(vsize_run(w.run), VRANKS, attempt),
        mem_mb=lambda w: cluster.mem_mb(vsize_run(w.run), VRANKS),
    log:
        f"{VWORK}/logs/run_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/validate_run.py {params.spec:q} {params.outdir:q} {params.sample:q} "
        "--np {threads} --lock={VLOCK:q} --postproc {params.postproc:q} {params.instrument:q} > {log:q} 2>&1"


# The full-size flume: no CPU lock (a run of hours must not hold the shared
# lock), started only on request; a killed run resumes from its restarts.
rule vrun_flume_full:
    output:
        f"{VWORK}/runs/flume_full/result.json",
    params:
        spec=lambda w: vrun_json("flume_full"),
        outdir=lambda w, output: os.path.dirname(output[0]),
        postproc=lambda w: vpostproc_of("flume_full"),
    # MPI ranks = threads: capped by --cores, changed with --set-threads vrun_flume_full=N;
    # not a param, so a finished run is not redone for another rank count (same deck hash)
    threads: VFULL_RANKS
    resources:
        mpi=mpi_resource(VFULL_RANKS),
        tasks=VFULL_RANKS,
        cpus_per_task=1,
        runtime=lambda w, attempt: cluster.runtime_min(vsize_run("flume_full"), VFULL_RANKS, attempt),
        mem_mb=lambda w: cluster.mem_mb(vsize_run("flume_full"), VFULL_RANKS),
    log:
        f"{VWORK}/logs/run_flume_full.log",
    shell:
        "{PY:q} workflow/scripts/validate_run.py {params.spec:q} {params.outdir:q} --np {threads} "
        "--lock '' --postproc {params.postproc:q} > {log:q} 2>&1"


rule vrun_flume_variant:
    input:
        # the base's fill, unless the variant deposits its own
        lambda w: [] if VRUNS[f"flume_full_{w.variant}"]["own_fill"] else [f"{VWORK}/runs/flume_full/result.json"],
    output:
        f"{VWORK}/runs/flume_full_{{variant}}/result.json",
    params:
        spec=vflume_variant_json,
        outdir=lambda w, output: os.path.dirname(output[0]),
        postproc=lambda w: vpostproc_of(f"flume_full_{w.variant}"),
    threads: VFULL_RANKS
    resources:
        mpi=mpi_resource(VFULL_RANKS),
        tasks=VFULL_RANKS,
        cpus_per_task=1,
        runtime=lambda w, attempt: cluster.runtime_min(vsize_run(f"flume_full_{w.variant}"), VFULL_RANKS, attempt),
        mem_mb=lambda w: cluster.mem_mb(vsize_run(f"flume_full_{w.variant}"), VFULL_RANKS),
    log:
        f"{VWORK}/logs/run_flume_full_{{variant}}.log",
    shell:
        "{PY:q} workflow/scripts/validate_run.py {params.spec:q} {params.outdir:q} --np {threads} "
        "--lock '' --postproc {params.postproc:q} > {log:q} 2>&1"


rule full_flume_sensitivity:
    input:
        full=f"{VWORK}/runs/flume_full/result.json",
        variants=lambda w: vresults("flume_sensitivity"),
    output:
        table=f"{VRES}/flume_sensitivity.csv",
        md=f"{VRES}/flume_sensitivity.md",
    params:
        archived=varchived_full_runs,
    log:
        f"{VWORK}/logs/flume_sensitivity.log",
    shell:
        "{PY:q} workflow/scripts/validate_flume_sensitivity.py {output.table:q} --md {output.md:q} "
        "--base {input.full:q} {params.archived:q} --variants {input.variants:q} > {log:q} 2>&1"


rule flume_scatter:
    input:
        base=f"{VWORK}/runs/flume_reduced/result.json",
        replicas=lambda w: vresults("flume_replica"),
    output:
        table=f"{VRES}/flume_scatter.csv",
        md=f"{VRES}/flume_scatter.md",
    log:
        f"{VWORK}/logs/flume_scatter.log",
    shell:
        "{PY:q} workflow/scripts/validate_flume_scatter.py {output.table:q} --md {output.md:q} "
        "--runs {input.base:q} {input.replicas:q} > {log:q} 2>&1"


# the short runs' table: the cannons and the reduced flume
rule validation_table:
    input:
        cannon=vresults("cannon"),
        flume=f"{VWORK}/runs/flume_reduced/result.json",
    output:
        table=f"{VRES}/validation.csv",
        md=f"{VRES}/validation_table.md",
        plot=f"{VRES}/plots/validation_profiles.png",
    log:
        f"{VWORK}/logs/validation_table.log",
    shell:
        "{PY:q} workflow/scripts/validate_table.py {output.table:q} --md {output.md:q} --plot {output.plot:q} "
        "--reference {VREF:q} --cannon {input.cannon:q} --flume {input.flume:q} > {log:q} 2>&1"


# the same with the full-size flume's rows, and those of the departures that have
# been run (params, not inputs: hours each, run by full_flume_sensitivity)
rule full_flume_table:
    input:
        cannon=vresults("cannon"),
        flume=f"{VWORK}/runs/flume_reduced/result.json",
        full=f"{VWORK}/runs/flume_full/result.json",
    output:
        table=f"{VRES}/validation_full_flume.csv",
        md=f"{VRES}/validation_full_flume.md",
        plot=f"{VRES}/plots/validation_full_flume_profiles.png",
    params:
        departures=VDEPARTURES,
    log:
        f"{VWORK}/logs/validation_full_flume.log",
    shell:
        "{PY:q} workflow/scripts/validate_table.py {output.table:q} --md {output.md:q} --plot {output.plot:q} "
        "--reference {VREF:q} --cannon {input.cannon:q} --flume {input.flume:q} --flume-full {input.full:q} "
        "--flume-departures {params.departures:q} > {log:q} 2>&1"


rule speed_vs_error_table:
    input:
        vresults("sve"),
    output:
        table=f"{VRES}/speed_vs_error.csv",
        md=f"{VRES}/speed_vs_error.md",
        plot=f"{VRES}/plots/speed_vs_error.png",
    params:
        # where the runs are: their results name the duplicates' (same_as) too
        runs_dir=lambda w, input: os.path.dirname(os.path.dirname(input[0])) if input else f"{VWORK}/runs",
    log:
        f"{VWORK}/logs/speed_vs_error.log",
    shell:
        "{PY:q} workflow/scripts/validate_speed.py {output.table:q} --md {output.md:q} --plot {output.plot:q} "
        "--config {VCONFIG_FILE:q} --runs-dir {params.runs_dir:q} > {log:q} 2>&1"


rule stability_table:
    input:
        vresults("stability"),
    output:
        table=f"{VRES}/stability.csv",
        md=f"{VRES}/stability.md",
    log:
        f"{VWORK}/logs/stability.log",
    shell:
        "{PY:q} workflow/scripts/validate_stability.py {output.table:q} --md {output.md:q} "
        "--config {VCONFIG_FILE:q} --results {input:q} > {log:q} 2>&1"


rule flume_history:
    input:
        f"{VWORK}/runs/flume_full/result.json",
    output:
        csv=f"{VRES}/flume_history.csv",
        md=f"{VRES}/flume_history.md",
        plot=f"{VRES}/plots/flume_history.png",
    params:
        lab=f"{VREF}/experiments_flow.csv",
    log:
        f"{VWORK}/logs/flume_history.log",
    shell:
        "{PY:q} workflow/scripts/validate_flume_history.py {input:q} "
        "--reference {params.lab:q} --csv {output.csv:q} --md {output.md:q} "
        "--plot {output.plot:q} > {log:q} 2>&1"


rule validation_report:
    input:
        vreport_sections,
    output:
        f"{VRES}/validation.md",
    log:
        f"{VWORK}/logs/validation_report.log",
    shell:
        "{PY:q} workflow/scripts/validate_report.py {output:q} {input:q} > {log:q} 2>&1"


rule validation:
    input:
        f"{VRES}/validation.csv",
        f"{VRES}/validation_table.md",
        f"{VRES}/validation.md",


rule speed_vs_error:
    input:
        f"{VRES}/speed_vs_error.csv",
        f"{VRES}/speed_vs_error.md",


rule stability:
    input:
        f"{VRES}/stability.csv",
        f"{VRES}/stability.md",


rule full_flume_validation:
    input:
        f"{VRES}/validation_full_flume.csv",
        f"{VRES}/validation_full_flume.md",
        f"{VRES}/flume_history.md",
