#!/usr/bin/env bash
# sim-core's lsim against scipy.signal.lsim, in one run: ns/sample for both and the ratio, then
# the whole-process comparison of `loopbook lsim` on a 1e6-row CSV with an equivalent
# python + scipy script (see bench/lsim_vs_scipy.py for what is timed).
#
#   bench/lsim_vs_scipy.sh [--no-build] [options of bench/lsim_vs_scipy.py]
#
# Sets up bench/.venv with scipy from PyPI if it is missing. Builds (release) the sim-core
# timing example and, when it builds, the loopbook CLI, in $CARGO_TARGET_DIR (default target/).
# A benchmark, not a test: run it on a quiet machine.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
venv="$root/bench/.venv"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"

build=1
if [[ "${1:-}" == "--no-build" ]]; then
    build=0
    shift
fi

if [[ ! -x "$venv/bin/python" ]]; then
    echo "setting up $venv (scipy 1.17.1, numpy) from PyPI" >&2
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet "scipy==1.17.1" numpy
fi

if [[ $build == 1 ]]; then
    cargo build --quiet --release -p sim-core --example lsim_timing
    if ! cargo build --quiet --release -p loopbook-cli 2>/dev/null; then
        echo "note: the loopbook CLI does not build yet; the whole-process part will be skipped" >&2
    fi
fi

exec "$venv/bin/python" "$root/bench/lsim_vs_scipy.py" --target-dir "$CARGO_TARGET_DIR" "$@"
