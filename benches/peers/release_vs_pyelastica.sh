#!/usr/bin/env bash
# Peer comparison of the noise-free release (Fig. 2a) with PyElastica (same system, same run).
#
#   bash benches/peers/release_vs_pyelastica.sh [--elements N ...] [--json-out FILE]
#
# 1. creates (or reuses) a virtualenv in benches/peers/.venv-elastica with pyelastica from PyPI
#    (it brings numpy and numba);
# 2. builds and runs our timing program `release_timing` (release) -> JSON of our medians and
#    answers at (𝓕, λ) = (40, 0.3) over 6 ℓ/V_f;
# 3. runs release_vs_pyelastica.py, which finds PyElastica's largest stable step at each
#    resolution, runs the same release for the same physical time and prints the table and the
#    ratios. Extra arguments go to release_vs_pyelastica.py. About 10 minutes on a 2-core machine
#    with the default resolutions (25, 50, 100 beam elements).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv-elastica"

. "$here/common.sh"
peer_venv release_vs_pyelastica "$venv" "elastica, numba, numpy" "pyelastica==1.0.0"

ours="$(mktemp "${TMPDIR:-/tmp}/bucklebot-release-XXXXXX.json")"
trap 'rm -f "$ours"' EXIT

peer_ours release_vs_pyelastica "$root" release_timing "$ours"

echo "release_vs_pyelastica: running PyElastica on the same release" >&2
"$venv/bin/python" "$here/release_vs_pyelastica.py" "$ours" "$@"
