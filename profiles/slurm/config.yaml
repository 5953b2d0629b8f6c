# A SLURM cluster: `snakemake --profile profiles/slurm results/table.md`
# (pip install snakemake-executor-plugin-slurm; it is in requirements.txt).
# Each rule's threads, mem_mb and runtime (minutes) become the job's request; edit the
# partition/account to your site. One job per scene per stage, up to `jobs` at once.
executor: slurm
jobs: 100
latency-wait: 60
rerun-incomplete: true
show-failed-logs: true
default-resources:
  slurm_partition: "cpu"
  slurm_account: ""
  mem_mb: 4000
  runtime: 120
# Stages that can use a GPU ask for one here once they exist (splat, dtm):
# set-resources:
#   splat:
#     slurm_partition: "gpu"
#     gres: "gpu:1"
