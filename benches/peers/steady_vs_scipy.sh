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

if ! "$venv/bin/python" -c "import numpy, scipy" >/dev/null 2>&1; then
    echo "steady_vs_scipy: creating virtualenv $venv (numpy, scipy)" >&2
    python3 -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check numpy scipy
fi

ours="$(mktemp "${TMPDIR:-/tmp}/bucklebot-peer-XXXXXX.json")"
trap 'rm -f "$ours"' EXIT

echo "steady_vs_scipy: building and running peer_timing (release)" >&2
(cd "$root" && cargo build --release --quiet -p bucklebot-benches --bin peer_timing)
(cd "$root" && cargo run --release --quiet -p bucklebot-benches --bin peer_timing) >"$ours"

echo "steady_vs_scipy: running scipy on the same cases" >&2
"$venv/bin/python" "$here/steady_vs_scipy.py" "$ours" "$@"
