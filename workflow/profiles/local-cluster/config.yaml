# The cluster path tested on one machine: the generic cluster executor with a
# local "submit" script, so the same rules run as on a scheduler.
#   snakemake --profile workflow/profiles/local-cluster
executor: cluster-generic
cluster-generic-submit-cmd: "workflow/profiles/local-cluster/submit.sh"
jobs: 2
latency-wait: 5
config:
  ranks: 1
