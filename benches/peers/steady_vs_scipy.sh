#!/usr/bin/env bash
# Peer comparison of the steady solver with scipy.integrate.solve_bvp (same problem, same run).
#
#   bash benches/peers/steady_vs_scipy.sh [--reps N] [--sweep-reps N] [--json-out FILE]
#
# 1. creates (or reuses) a virtualenv in benches/peers/.venv with numpy and scipy from PyPI;
# 2. builds and runs our timing program `peer_timing` (release) -> JSON of our medians/answers;
# 3. runs steady_vs_scipy.py, which times solve_bvp on the same cases, computes the references
#    (exact elliptic solution at λ = 0, DOP853 shooting at λ > 0) and prints the table.
# Extra arguments go to steady_vs_scipy.py. Takes about 2 minutes on a 2-core machine.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"

. "$here/common.sh"
peer_venv steady_vs_scipy "$venv" "numpy, scipy" numpy scipy

ours="$(mktemp "${TMPDIR:-/tmp}/bucklebot-peer-XXXXXX.json")"
trap 'rm -f "$ours"' EXIT

peer_ours steady_vs_scipy "$root" peer_timing "$ours"

echo "steady_vs_scipy: running scipy on the same cases" >&2
"$venv/bin/python" "$here/steady_vs_scipy.py" "$ours" "$@"
