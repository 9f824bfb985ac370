# One LIGGGHTS scene run per sweep point (cannon or slow drag, chosen by Fr).
# The run folder keeps the deck, params.yaml, force.csv, dumps, the LIGGGHTS
# log and provenance.json; a failed run fails here with LIGGGHTS' reason.
# Only provenance.json (written last) is declared: Snakemake then never
# deletes the partial force.csv and restart files of an interrupted run,
# which run_scene.py continues (decks.scenes.run_scene, restart files).
rule scene_run:
    input:
        sample=lambda w: f"{RESULTS}/samples/{RUNS[w.run]['sample']}/sample.data",
    output:
        provenance=f"{RESULTS}/runs/{{run}}/provenance.json",
    params:
        scene=lambda w: RUNS[w.run]["scene"],
        overrides=lambda w: as_json(RUNS[w.run]["overrides"]),
        outdir=lambda w: f"{RESULTS}/runs/{w.run}",
        # not read by the command: a changed plugin, template or scene default reruns the run
        # (Snakemake's params trigger), as its record's key changes (pipeline.record_keys)
        code=lambda w: code_fingerprint(RUNS[w.run]["scene"]),
    threads: lambda w: run_ranks(w.run)
    resources:
        mpi=lambda w: mpi_resource(run_ranks(w.run)),
        tasks=lambda w: run_ranks(w.run),
        cpus_per_task=1,
        runtime=lambda w, attempt: cluster.runtime_min(scene_size(w.run), run_ranks(w.run), attempt),
        mem_mb=lambda w: cluster.mem_mb(scene_size(w.run), run_ranks(w.run)),
    log:
        f"{RESULTS}/logs/run_{{run}}.log",
    shell:
        "LIGGGHTS_MPI_LAUNCHER={MPI_LAUNCHER:q} {PY:q} workflow/scripts/run_scene.py {params.scene:q} {params.outdir:q} --np {threads} "
        "--sample {input.sample:q} --overrides {params.overrides:q} > {log:q} 2>&1"


#: run ids of the sweep (pipeline.sweep.expand: <method>_<obstacle>_...) and of the
#: studies (their prefixes): a sweep run's reduction draws its report's plots, a
#: study's run (a committed record, no report) skips them (2-3 s of matplotlib a run)
SWEEP_RUN_RE = "(?:cannon|slow_drag)_[^/]+"
STUDY_RUN_RE = "(?:atlas|atlasref|param|mat|choice|bed)_[^/]+"


rule summarize_run:
    input:
        provenance=f"{RESULTS}/runs/{{run}}/provenance.json",
    wildcard_constraints:
        run=SWEEP_RUN_RE,
    output:
        summary=f"{RESULTS}/runs/{{run}}/summary.json",
        plot=report(f"{RESULTS}/plots/force_{{run}}.png", caption="../report/force_history.rst",
                    category="Force histories", subcategory=report_run_group, labels=report_run_labels),
        side=report(f"{RESULTS}/plots/side_{{run}}.png", caption="../report/side_view.rst",
                    category="Side views", subcategory=report_run_group, labels=report_run_labels),
    params:
        labels=lambda w: as_json(run_labels(w.run)),
        # a run's own reduction (the atlas'), else the sweep's
        reduction=lambda w: as_json(RUNS[w.run].get("reduction", config.get("reduction", {}).get("postproc", {}))),
        run_dir=lambda w: f"{RESULTS}/runs/{w.run}",
    # a finished run's reduction and record first: a session that stops loses no finished run
    priority: 10
    log:
        f"{RESULTS}/logs/summary_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/summarize_run.py {params.run_dir:q} {output.summary:q} "
        "--labels {params.labels:q} --reduction {params.reduction:q} --force-plot {output.plot:q} --side-view {output.side:q} > {log:q} 2>&1"


rule summarize_study_run:
    input:
        provenance=f"{RESULTS}/runs/{{run}}/provenance.json",
    wildcard_constraints:
        run=STUDY_RUN_RE,
    output:
        summary=f"{RESULTS}/runs/{{run}}/summary.json",
    params:
        labels=lambda w: as_json(run_labels(w.run)),
        reduction=lambda w: as_json(RUNS[w.run].get("reduction", config.get("reduction", {}).get("postproc", {}))),
        run_dir=lambda w: f"{RESULTS}/runs/{w.run}",
    # a finished run's reduction and record first: a session that stops loses no finished run
    priority: 10
    log:
        f"{RESULTS}/logs/summary_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/summarize_run.py {params.run_dir:q} {output.summary:q} "
        "--labels {params.labels:q} --reduction {params.reduction:q} > {log:q} 2>&1"


# ParaView files on request: snakemake vtk
rule vtk_run:
    input:
        summary=f"{RESULTS}/runs/{{run}}/summary.json",
    output:
        f"{RESULTS}/vtk/{{run}}.vtk",
    params:
        run_dir=lambda w: f"{RESULTS}/runs/{w.run}",
        tmp=lambda w: f"{RESULTS}/vtk/{w.run}.summary.json",
    log:
        f"{RESULTS}/logs/vtk_{{run}}.log",
    shell:
        "{PY:q} workflow/scripts/summarize_run.py {params.run_dir:q} {params.tmp:q} --vtk {output:q} > {log:q} 2>&1 "
        "&& rm {params.tmp:q}"


rule vtk:
    input:
        expand(f"{RESULTS}/vtk/{{run}}.vtk", run=sorted(RUNS)),
