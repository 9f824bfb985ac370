# Per-run summaries -> Cd table -> power-law fits -> Cd(Fr) plots.
# Seconds of work on small files: on a cluster they run where Snakemake does,
# not as jobs that wait in the queue (the report too, report.smk).
localrules: cd_table, cd_fits
rule cd_table:
    input:
        expand(f"{RESULTS}/runs/{{run}}/summary.json", run=sorted(RUNS)),
    output:
        report(f"{RESULTS}/cd_table.csv", caption="../report/cd_table.rst", category="Cd(Fr)", subcategory="Tables"),
    log:
        f"{RESULTS}/logs/cd_table.log",
    shell:
        "{PY:q} workflow/scripts/make_tables.py table {output:q} {input:q} > {log:q} 2>&1"


rule cd_fits:
    input:
        f"{RESULTS}/cd_table.csv",
    output:
        fits=report(f"{RESULTS}/cd_fits.csv", caption="../report/cd_fits.rst", category="Cd(Fr)",
                    subcategory="Tables"),
        plot=report(f"{RESULTS}/plots/cd_fr.png", caption="../report/cd_fr.rst", category="Cd(Fr)",
                    subcategory="Curves and fits"),
    params:
        ranges=as_json(config.get("reduction", {}).get("fit_ranges", [[0.16, 1.6], [1.6, 4.4], [4.8, 7.2], [7.6, 11.2]])),
    log:
        f"{RESULTS}/logs/cd_fits.log",
    shell:
        "{PY:q} workflow/scripts/make_tables.py fits {output.fits:q} {input:q} --ranges {params.ranges:q} "
        "--plot {output.plot:q} > {log:q} 2>&1"
