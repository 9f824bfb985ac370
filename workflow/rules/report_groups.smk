# How the figures of Snakemake's HTML report (snakemake --report, captions in
# workflow/report/) are grouped: a run's force history and side view under its
# scene, obstacle and alpha_c, labelled by Fr and seed so that the report's
# table of each group reads as the sweep does. Functions of the wildcards,
# evaluated when the report is made, not when the runs are.
def report_run_group(wildcards):
    r = RUNS[wildcards.run]
    return f"{r['scene']}, {r['obstacle']}, alpha_c = {float(r['alpha_c']):g}"


def report_run_labels(wildcards):
    r = RUNS[wildcards.run]
    return {"run": wildcards.run, "Fr": float(r["Fr"]), "seed": int(r["seed"])}
