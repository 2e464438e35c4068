#!/bin/bash
# One shard of a `bucklebot simulate` job of many runs per Slurm array task (docs/CLUSTER.md).
#
#   sbatch --array=0-7 docs/cluster/simulate.sbatch FILE.toml [--duration D] [--seed S]
#
# Task I of an array of N runs the runs k with k % N == I into runs/I of the submission
# directory; then, once every task has ended,
#
#   target/release/bucklebot merge FILE.toml runs/[0-9]* --out merged [--duration D] [--seed S]
#
# Build first (`cargo build --release -p bucklebot-cli`) or point BUCKLEBOT at the binary. A task
# run again (requeued after a time limit or preemption, or the array resubmitted) goes on from
# its checkpoints if its folder holds an unfinished summary, and does nothing if it finished.
# The log goes to the submission directory itself: Slurm opens it before the script runs, so
# it cannot be in a folder the script creates.
#SBATCH --job-name=bucklebot-simulate
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=04:00:00
#SBATCH --output=slurm-simulate-%A_%a.log
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-(N-1)}"
count=${SLURM_ARRAY_TASK_COUNT:?submit with sbatch --array=0-(N-1)}
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-$((count - 1))}" != $((count - 1)) ]; then
    echo "error: use --array=0-$((count - 1)) (contiguous from 0)" >&2
    exit 2
fi
file=${1:?usage: sbatch --array=0-(N-1) docs/cluster/simulate.sbatch FILE.toml [options]}
shift
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-2}
bucklebot=${BUCKLEBOT:-$PWD/target/release/bucklebot}
dir=runs/$SLURM_ARRAY_TASK_ID
mkdir -p runs
if [ -f "$dir/summary.json" ]; then
    if grep -q '"status": "finished"' "$dir/summary.json"; then
        echo "$dir: shard already finished"
        exit 0
    fi
    exec "$bucklebot" simulate "$file" --resume "$dir" --quiet "$@"
fi
exec "$bucklebot" simulate "$file" --shard "$SLURM_ARRAY_TASK_ID/$count" --out "$dir" --quiet "$@"
