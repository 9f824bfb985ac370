# SLURM profile (snakemake-executor-plugin-slurm):
#   snakemake --profile workflow/profiles/slurm --configfile config/full.yaml
# Set the account and partition of your cluster here (or --default-resources).
# What each job asks for (docs/pipeline.md#clusters, docs/decisions/0027):
# - a LIGGGHTS run (rules sample, scene_run) is one job of `ranks` MPI ranks
#   (below; the only place the number is set), one SLURM task of one CPU each
#   (the rules' tasks and cpus_per_task), started with srun, its wall time
#   (`runtime`, minutes) and memory (`mem_mb`) estimated by the rules from the
#   run's grains x steps (pipeline/cluster.py), doubled wall time on the retry;
# - a run's reduction (summarize_run) is one task of one CPU with the defaults
#   below; the tables, fits and report run where Snakemake runs (localrules).
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
rerun-incomplete: true
default-resources:
  slurm_account: "your_account"
  slurm_partition: "your_partition"
  runtime: 30            # minutes: a reduction (the atlas' longest: about 4 min on 2 cores)
  mem_mb: 2000           # one snapshot of the dumps at a time, the force series, pandas
set-resources:
  # all ranks of a run on one node: the job's CPU set then holds every rank, so
  # Snakemake inside the job does not cap `threads` (= ranks, passed as --np)
  # at the first node's share, and the ranks talk through shared memory
  sample:
    nodes: 1
  scene_run:
    nodes: 1
config:
  ranks: 8
  mpi_launcher: "srun"
