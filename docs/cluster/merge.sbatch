#!/bin/bash
# Assembles the shards of docs/cluster/reproduce.sbatch into out/ (docs/CLUSTER.md):
#
#   sbatch --dependency=afterok:JOBID docs/cluster/merge.sbatch
# The log goes to the submission directory itself: Slurm opens it before the script runs, so
# it cannot be in a folder the script creates.
#SBATCH --job-name=bucklebot-merge
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=00:30:00
#SBATCH --output=slurm-merge-%j.log
set -euo pipefail
xtask=${BUCKLEBOT_XTASK:-$PWD/target/release/xtask}
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-2}
exec "$xtask" merge shards/[0-9]* --out "${1:-out}"
