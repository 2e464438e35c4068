#!/bin/bash
# One shard of `cargo xtask reproduce` per Slurm array task (docs/CLUSTER.md).
#
#   sbatch --array=0-3 docs/cluster/reproduce.sbatch [FIGURE ...] [--quick]
#
# Task I of an array of N computes the I-th of N disjoint parts of every figure's runs into
# shards/I of the submission directory; `docs/cluster/merge.sbatch` (or
# `target/release/xtask merge shards/* --out out`) assembles them. Submit from the checkout,
# with the binary built first (`cargo build --release -p xtask`: the tasks must not all compile
# at once), or point BUCKLEBOT_XTASK at the binary.
# The log goes to the submission directory itself: Slurm opens it before the script runs, so
# it cannot be in a folder the script creates.
#SBATCH --job-name=bucklebot-shard
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --output=slurm-shard-%A_%a.log
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-(N-1)}"
count=${SLURM_ARRAY_TASK_COUNT:?submit with sbatch --array=0-(N-1)}
# A task's index must lie in 0..count: an array such as --array=1-4 or 0-7:2 would leave
# parts of the runs in no shard (the merge would then refuse and name the missing runs).
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-$((count - 1))}" != $((count - 1)) ]; then
    echo "error: use --array=0-$((count - 1)) (contiguous from 0)" >&2
    exit 2
fi
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-2}
xtask=${BUCKLEBOT_XTASK:-$PWD/target/release/xtask}
mkdir -p shards
exec "$xtask" reproduce "$@" --shard "$SLURM_ARRAY_TASK_ID/$count" --out "shards/$SLURM_ARRAY_TASK_ID"
