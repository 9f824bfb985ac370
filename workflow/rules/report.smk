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
        "{PY:q} workflow/scripts/make_report.py {output:q} --table {input.table:q} --fits {input.fits:q} "
        "--cd-plot {input.plot:q} --force-plots {input.forces:q} --side-views {input.sides:q} > {log:q} 2>&1"
