# Cd(Fr, alpha_c) of granular flows on obstacles, with LIGGGHTS.
#   meshes -> deposit samples -> decks -> LIGGGHTS (mpirun) -> reductions
#   -> per-run summaries -> cd_table.csv -> cd_fits.csv -> plots -> report
# snakemake --cores 2                      (config/config.yaml: the small default)
# snakemake --cores 2 --configfile config/full.yaml
# snakemake --profile workflow/profiles/slurm --configfile config/full.yaml
# snakemake --cores 2 validation | speed_vs_error | stability | bench  (config/validation.yaml)
# snakemake --cores 2 atlas                 (config/atlas.yaml: the Cd(Fr, alpha_c) atlas, data/)
from snakemake.utils import min_version, validate

min_version("8.0")

configfile: "config/config.yaml"
validate(config, "config/schema.yaml")

include: "workflow/rules/common.smk"
include: "workflow/rules/samples.smk"
include: "workflow/rules/runs.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/bench.smk"
include: "workflow/rules/validation.smk"
include: "workflow/rules/atlas.smk"


rule all:
    default_target: True
    input:
        f"{RESULTS}/cd_table.csv",
        f"{RESULTS}/cd_fits.csv",
        f"{RESULTS}/plots/cd_fr.png",
        f"{RESULTS}/report.md",
