# Shared steps of the peer scripts (sourced by steady_vs_scipy.sh and release_vs_pyelastica.sh).

# peer_venv NAME VENV IMPORTS PACKAGE...: creates the virtualenv VENV with the packages from PyPI
# unless its python can already `import IMPORTS` (a comma-separated module list).
peer_venv() {
    local name="$1" venv="$2" imports="$3"
    shift 3
    if ! "$venv/bin/python" -c "import $imports" >/dev/null 2>&1; then
        echo "$name: creating virtualenv $venv ($*)" >&2
        python3 -m venv "$venv"
        "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$@"
    fi
}

# peer_ours NAME ROOT BIN OUT: builds the benches' timing program BIN (release) in the workspace
# ROOT and writes its JSON to OUT.
peer_ours() {
    local name="$1" root="$2" bin="$3" out="$4"
    echo "$name: building and running $bin (release)" >&2
    (cd "$root" && cargo build --release --quiet -p bucklebot-benches --bin "$bin")
    (cd "$root" && cargo run --release --quiet -p bucklebot-benches --bin "$bin") >"$out"
}
