#!/usr/bin/env bash
# CI for the Python package (called by .ci/run after `cargo test`): a fresh
# virtualenv, the pinned tools, `pip install ./crates/omnisynth-py` (maturin
# builds the abi3 wheel), the Rust reference-value example the tests compare
# with, then the pytest suite (the OMPL example test included). Fails on any
# failure and when pytest collected no test (exit 5).
set -euo pipefail
cd "$(dirname "$0")/../.."

VENV="${OMNISYNTH_PY_VENV:-$PWD/target/py-venv}"
rm -rf "$VENV"
python3 -m venv "$VENV"
# As if activated: maturin's build hook runs `maturin` from PATH.
export VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH"
PY="$VENV/bin/python"
"$PY" -m pip install -q --upgrade pip
# Versions verified together on CPython 3.11 (ompl 2.0.1: manylinux wheel).
"$PY" -m pip install -q maturin==1.16.0 pytest==9.2.0 numpy==2.4.6 ompl==2.0.1

# The README's install command (build isolation off: the pinned maturin builds it).
"$PY" -m pip install -q --no-build-isolation ./crates/omnisynth-py
cargo build --release -p omnisynth-py --example rust_values

# A runtime dir for the GPU tests (lavapipe serves them); without one the GPU
# crate makes a private one while wgpu initialises (issue 28).
if [ -z "${XDG_RUNTIME_DIR:-}" ] || [ ! -d "$XDG_RUNTIME_DIR" ]; then
  export XDG_RUNTIME_DIR="$(mktemp -d)"
  chmod 700 "$XDG_RUNTIME_DIR"
fi

cd crates/omnisynth-py
set +e
"$PY" -m pytest -q -p no:cacheprovider tests
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "ci.sh: pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
