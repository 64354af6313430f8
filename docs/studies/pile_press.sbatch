#!/bin/bash
# The pile-press study (docs/studies/pile_press.toml) as a Slurm array job: each array task runs
# one shard of the 400 cases, found from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT, and
# writes results/pile_press/pile_press.shard-K-of-N.csv; the merge job then checks that every
# case is present once and writes pile_press.csv, its schema and the heat maps.
#
# Build once on the login node (the tasks share the file system):
#   cargo build --release --features parallel --example pile_press_study
# Submit the shards and the merge after them:
#   jid=$(sbatch --parsable docs/studies/pile_press.sbatch)
#   sbatch --dependency=afterok:$jid --wrap \
#     "target/release/examples/pile_press_study --merge 8 --out results/pile_press"
#
#SBATCH --job-name=pile-press-study
#SBATCH --array=0-7
#SBATCH --cpus-per-task=4
#SBATCH --time=00:20:00
#SBATCH --output=results/pile_press/slurm-%A_%a.out
set -euo pipefail
# One rayon thread per CPU that Slurm gave the task.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
exec target/release/examples/pile_press_study \
  --study "${STUDY_FILE:-docs/studies/pile_press.toml}" \
  --out "${STUDY_OUT:-results/pile_press}" --quiet
