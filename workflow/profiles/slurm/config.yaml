# SLURM profile (snakemake-executor-plugin-slurm):
#   snakemake --profile workflow/profiles/slurm --configfile config/full.yaml
# Each LIGGGHTS run is one SLURM job of `tasks` MPI ranks; set the account and
# partition of your cluster here or with --default-resources.
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
rerun-incomplete: true
default-resources:
  slurm_account: "your_account"
  slurm_partition: "your_partition"
  runtime: 60            # minutes
  mem_mb_per_cpu: 1500
  tasks: 1
set-resources:
  sample:
    tasks: 8
    runtime: 240
  scene_run:
    tasks: 8
    runtime: 600
config:
  ranks: 8
  mpi_launcher: "srun"
