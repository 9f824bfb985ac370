# Deposit samples: one per distinct deposit parameter set and seed, shared by
# every run that can use it.
rule sample:
    output:
        sample=f"{RESULTS}/samples/{{sample}}/sample.data",
        desc=f"{RESULTS}/samples/{{sample}}/sample.yaml",
    params:
        overrides=lambda w: as_json(SAMPLES[w.sample]["overrides"]),
        outdir=lambda w: f"{RESULTS}/samples/{w.sample}",
    threads: RANKS
    resources:
        mpi="mpirun",
        tasks=RANKS,
    log:
        f"{RESULTS}/logs/sample_{{sample}}.log",
    shell:
        "LIGGGHTS_MPI_LAUNCHER={MPI_LAUNCHER} {PY} workflow/scripts/run_scene.py deposit {params.outdir} --np {threads} "
        "--overrides {params.overrides} > {log} 2>&1"
