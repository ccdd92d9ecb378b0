#!/usr/bin/env bash
# Makes the MAT-files that other programs wrote from sample.mat, for tests/fixtures.rs:
#
#   scipy.mat, scipy-compressed.mat   scipy.io.loadmat(sample.mat), saved again with
#                                     scipy.io.savemat (plain, and do_compression=True)
#   octave-v6.mat, octave-v7.mat      Octave: load('sample.mat'), then save -v6 and -v7
#                                     (-v7 compresses every variable, as MATLAB's save does)
#
# sample.csv is a recording written by loopbook-recording; sample.mat is its conversion by
# `loopbook recording convert`, which this script redoes first (tests/fixtures.rs checks that
# both are what the crate writes today). Needs bench/.venv with scipy (see
# bench/lsim_vs_scipy.sh) and Debian's octave package. Run from anywhere:
#
#   crates/recording/tests/data/make.sh
#
# Writes VERSIONS with the versions of the tools that made the files.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../../.." && pwd)"
python="${LOOPBOOK_PYTHON:-$root/bench/.venv/bin/python}"
cd "$here"
cargo run --quiet --manifest-path "$root/Cargo.toml" -p loopbook-cli -- recording convert sample.csv sample.mat >/dev/null
"$python" - <<'PY'
import scipy.io
m = scipy.io.loadmat("sample.mat")
v = {"ScopeData": m["ScopeData"], "LoopbookMeta": m["LoopbookMeta"]}
scipy.io.savemat("scipy.mat", v)
scipy.io.savemat("scipy-compressed.mat", v, do_compression=True)
PY
octave-cli --no-gui --quiet --eval "load('sample.mat'); save('-v6', 'octave-v6.mat', 'ScopeData', 'LoopbookMeta'); save('-v7', 'octave-v7.mat', 'ScopeData', 'LoopbookMeta');"
{
    echo "scipy $("$python" -c 'import scipy; print(scipy.__version__)'), numpy $("$python" -c 'import numpy; print(numpy.__version__)'), Python $("$python" -c 'import platform; print(platform.python_version())')"
    octave-cli --version | head -1
} > VERSIONS
cat VERSIONS
