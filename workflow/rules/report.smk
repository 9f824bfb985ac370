# A Markdown report with the Cd(Fr) curves, the fits and the force histories.
localrules: report
rule report:
    input:
        table=f"{RESULTS}/cd_table.csv",
        fits=f"{RESULTS}/cd_fits.csv",
        plot=f"{RESULTS}/plots/cd_fr.png",
        forces=expand(f"{RESULTS}/plots/force_{{run}}.png", run=sorted(RUNS)),
        sides=expand(f"{RESULTS}/plots/side_{{run}}.png", run=sorted(RUNS)),
    output:
        f"{RESULTS}/report.md",
    log:
        f"{RESULTS}/logs/report.log",
    shell:
        "{PY} workflow/scripts/make_report.py {output} --table {input.table} --fits {input.fits} "
        "--cd-plot {input.plot} --force-plots {input.forces} --side-views {input.sides} > {log} 2>&1"
