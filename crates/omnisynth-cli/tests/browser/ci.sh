#!/usr/bin/env bash
# The browser test of `omnisynth explore` (called by .ci/run): a virtualenv
# with the pinned Playwright and pytest, the release binary, two servers on
# free ports (`omnisynth explore --port 0`, in model and in physical units,
# their URLs read from their stdout), the pytest suite in tests/browser
# against them in Debian's headless Chromium (/usr/bin/chromium, never a
# downloaded browser), then the servers stopped.
# Artefacts (screenshot, timings, server log) in target/explore-test/.
# Fails on any failure, when pytest collected no test (exit 5), when the
# server died or printed a panic.
set -euo pipefail
cd "$(dirname "$0")/../../../.."

OUT="$PWD/target/explore-test"
mkdir -p "$OUT"
rm -f "$OUT/screenshot.png" "$OUT/timings.json"
VENV="${OMNISYNTH_BROWSER_VENV:-$PWD/target/browser-venv}"
PINS="playwright==1.66.0 pytest==9.2.0"
if [ "$(cat "$VENV/.pins" 2>/dev/null)" != "$PINS" ]; then
  rm -rf "$VENV"
  python3 -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --upgrade pip
  # shellcheck disable=SC2086
  "$VENV/bin/python" -m pip install -q $PINS
  echo "$PINS" > "$VENV/.pins"
fi
PY="$VENV/bin/python"

cargo build --release -p omnisynth-cli
BIN="$PWD/target/release/omnisynth"

# Two servers: model units, and a physical robot (L = 0.2 m, V = 0.5 m/s).
SERVERS=()
stop() {
  for pid in "${SERVERS[@]}"; do kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
}
trap stop EXIT
# start NAME ARGS...: start a server logging to $OUT/NAME.{out,err}; its URL in $URL.
start() {
  local name="$1"
  shift
  "$BIN" explore --port 0 "$@" > "$OUT/$name.out" 2> "$OUT/$name.err" &
  local pid=$!
  SERVERS+=("$pid")
  URL=""
  for _ in $(seq 100); do
    URL="$(head -n 1 "$OUT/$name.out" 2>/dev/null || true)"
    [ -n "$URL" ] && break
    kill -0 "$pid" 2>/dev/null || { cat "$OUT/$name.err" >&2; echo "ci.sh: the $name server did not start" >&2; exit 1; }
    sleep 0.1
  done
  [ -n "$URL" ] || { echo "ci.sh: the $name server printed no URL" >&2; exit 1; }
  echo "ci.sh: omnisynth explore $* at $URL"
}
start server
MODEL_URL="$URL"
start server-si --wheel-distance 0.2 --rim-speed 0.5
SI_URL="$URL"

set +e
EXPLORE_URL="$MODEL_URL" EXPLORE_URL_SI="$SI_URL" EXPLORE_ARTEFACTS="$OUT" \
  "$PY" -m pytest -q -s -p no:cacheprovider crates/omnisynth-cli/tests/browser
rc=$?
set -e
for pid in "${SERVERS[@]}"; do
  if ! kill -0 "$pid" 2>/dev/null; then
    echo "ci.sh: a server died during the test" >&2
    rc=1
  fi
done
if grep -q panicked "$OUT"/server*.err; then
  echo "ci.sh: a server panicked:" >&2
  cat "$OUT"/server*.err >&2
  rc=1
fi
if [ "$rc" -eq 5 ]; then
  echo "ci.sh: pytest collected no tests" >&2
  exit 1
fi
if [ "$rc" -eq 0 ] && [ -f "$OUT/screenshot.png" ]; then
  echo "ci.sh: screenshot $OUT/screenshot.png, timings $OUT/timings.json"
fi
exit "$rc"
