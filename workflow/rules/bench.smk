# Throughput benchmark (workflow/scripts/bench_all.py): the cannon scene at
# ~20 000 and ~100 000 grains, walton plugin vs built-in hooke/history and
# hooke/hysteresis (1, 2 MPI ranks) vs YADE (1, 2 threads), the peak memory of
# a 140 000-grain scene, the contact-law block benchmark, and results/bench.md.
# Timed runs hold /tmp/cpu.lock; run it alone (`snakemake bench --cores 1`).
# `snakemake bench_quick`: 20 000 grains only (about 3 minutes).
BENCH_DEPS = ["workflow/scripts/bench_all.py", "workflow/scripts/bench_cannon.py",
              "workflow/scripts/bench_report.py", "workflow/scripts/bench_contact.py",
              "bench/yade_cannon.py"]


rule bench:
    input:
        BENCH_DEPS,
    output:
        md=f"{RESULTS}/bench.md",
        table=f"{RESULTS}/bench_cannon.csv",
    threads: 2
    log:
        f"{RESULTS}/logs/bench.log",
    shell:
        "{PY:q} workflow/scripts/bench_all.py --results {RESULTS:q} 2>&1 | tee {log:q}"


rule bench_quick:
    input:
        BENCH_DEPS,
    threads: 2
    log:
        f"{RESULTS}/logs/bench_quick.log",
    shell:
        "{PY:q} workflow/scripts/bench_all.py --quick --results {RESULTS:q} 2>&1 | tee {log:q}"
