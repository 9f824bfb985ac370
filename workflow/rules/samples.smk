# Deposit samples: one per distinct deposit parameter set and seed, shared by
# every run that can use it.
rule sample:
    output:
        sample=f"{RESULTS}/samples/{{sample}}/sample.data",
        desc=f"{RESULTS}/samples/{{sample}}/sample.yaml",
    params:
        overrides=lambda w: as_json(SAMPLES[w.sample]["overrides"]),
        outdir=lambda w: f"{RESULTS}/samples/{w.sample}",
        code=lambda w: code_fingerprint("deposit"),     # as scene_run's: other code, a new deposit
    threads: lambda w: sample_ranks(w.sample)
    resources:
        mpi=lambda w: mpi_resource(sample_ranks(w.sample)),
        tasks=lambda w: sample_ranks(w.sample),
        cpus_per_task=1,
        runtime=lambda w, attempt: cluster.runtime_min(sample_size(w.sample), sample_ranks(w.sample), attempt),
        mem_mb=lambda w: cluster.mem_mb(sample_size(w.sample), sample_ranks(w.sample)),
    log:
        f"{RESULTS}/logs/sample_{{sample}}.log",
    shell:
        "LIGGGHTS_MPI_LAUNCHER={MPI_LAUNCHER:q} {PY:q} workflow/scripts/run_scene.py deposit {params.outdir:q} --np {threads} "
        "--overrides {params.overrides:q} > {log:q} 2>&1"
