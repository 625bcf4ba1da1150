#!/usr/bin/env bash
# Issue 28's probe, run by .ci/run after the Python and C suites: builds the
# CLI and the C library, then repeats every reproducer of the issue against
# the binary, the Python package (the virtualenv crates/omnisynth-py/ci.sh
# made) and the C library (through ctypes), one line per check. Exits
# non-zero if any check fails, and when something it needs is missing: it
# never skips.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../../../.." && pwd)
cd "$root"

venv="${OMNISYNTH_PY_VENV:-$root/target/py-venv}"
py="$venv/bin/python"
if ! [ -x "$py" ] || ! "$py" -c "import omnisynth, numpy" 2>/dev/null; then
    echo "probe: no Python with omnisynth in $venv; run bash crates/omnisynth-py/ci.sh first" >&2
    exit 1
fi

cargo build --release -p omnisynth-cli
cargo build --release -p omnisynth-c
target_dir=$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
bin="$target_dir/release/omnisynth"
lib="$target_dir/release/libomnisynth_c.so"
for f in "$bin" "$lib"; do
    [ -f "$f" ] || { echo "probe: $f was not built" >&2; exit 1; }
done
exec "$py" "$here/probe.py" --bin "$bin" --libc "$lib"
