#!/bin/sh
# "Submits" a Snakemake job script by running it in the background and
# printing a job id, as sbatch/qsub would.  Snakemake itself watches the job's
# finished/failed markers.
jobscript=$1
logdir=${SNAKEMAKE_LOCAL_CLUSTER_LOGS:-results/logs/cluster}
mkdir -p "$logdir"
nohup sh "$jobscript" > "$logdir/$(basename "$jobscript").out" 2>&1 &
echo $!
