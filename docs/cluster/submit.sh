#!/bin/bash
# Builds once, submits N shards as a Slurm job array and the merge after them (docs/CLUSTER.md).
#
#   docs/cluster/submit.sh N [FIGURE ...] [--quick]
set -euo pipefail
n=${1:?usage: docs/cluster/submit.sh N [FIGURE ...] [--quick]}
shift
cd "$(dirname "$0")/../.."
cargo build --release -p xtask
mkdir -p shards
job=$(sbatch --parsable --array=0-$((n - 1)) docs/cluster/reproduce.sbatch "$@")
echo "shards: job array $job (0-$((n - 1)))"
sbatch --parsable --dependency=afterok:"${job%%;*}" docs/cluster/merge.sbatch
