#!/bin/bash
# Runs docs/cluster/reproduce.sbatch and merge.sbatch on this machine without Slurm, as an array
# of N tasks would (SLURM_ARRAY_TASK_ID/COUNT set by hand, the tasks one after the other), into
# DIR/shards and DIR/out; with --compare also runs the whole reproduce into DIR/whole and diffs
# it against the merge (every file but meta.json and the scenario runs' wall_time_s).
#
#   docs/cluster/local.sh N DIR [--compare] [FIGURE ...] [--quick]
set -euo pipefail
n=${1:?usage: docs/cluster/local.sh N DIR [--compare] [FIGURE ...] [--quick]}
dir=${2:?usage: docs/cluster/local.sh N DIR [--compare] [FIGURE ...] [--quick]}
shift 2
compare=0
if [ "${1:-}" = --compare ]; then compare=1; shift; fi
repo=$(cd "$(dirname "$0")/../.." && pwd)
xtask=$repo/target/release/xtask
(cd "$repo" && cargo build --release -p xtask)
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
rm -rf "$dir/shards" "$dir/out" "$dir/whole"
mkdir -p "$dir/shards"
for i in $(seq 0 $((n - 1))); do
    start=$(date +%s.%N)
    (cd "$dir" && SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_TASK_COUNT=$n SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_MAX=$((n - 1)) \
        BUCKLEBOT_XTASK="$xtask" bash "$repo/docs/cluster/reproduce.sbatch" "$@" 2>"$dir/shards/task-$i.log")
    printf 'task %d/%d: %.1f s\n' "$i" "$n" "$(echo "$(date +%s.%N) - $start" | bc)"
done
start=$(date +%s.%N)
(cd "$dir" && BUCKLEBOT_XTASK="$xtask" bash "$repo/docs/cluster/merge.sbatch" 2>"$dir/shards/merge.log")
printf 'merge: %.1f s\n' "$(echo "$(date +%s.%N) - $start" | bc)"
if [ $compare = 1 ]; then
    start=$(date +%s.%N)
    "$xtask" reproduce "$@" --force --out "$dir/whole" 2>"$dir/whole.log"
    printf 'whole: %.1f s\n' "$(echo "$(date +%s.%N) - $start" | bc)"
    if diff -r -x meta.json -I '"wall_time_s"' "$dir/whole" "$dir/out"; then
        echo "merged = whole: every file identical (meta.json and wall_time_s aside)"
    else
        echo "merged differs from whole" >&2
        exit 1
    fi
fi
