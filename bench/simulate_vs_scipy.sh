#!/usr/bin/env bash
# `loopbook simulate` on the friction motor model against the same simulation with scipy's
# solve_ivp, whole process against whole process (see bench/simulate_vs_scipy.py).
#
#   bench/simulate_vs_scipy.sh [--no-build] [--repeat N]
#
# Sets up bench/.venv with scipy from PyPI if it is missing and builds the CLI in release.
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
    cargo build --quiet --release -p loopbook-cli
fi
exec "$venv/bin/python" "$root/bench/simulate_vs_scipy.py" --target-dir "$CARGO_TARGET_DIR" "$@"
