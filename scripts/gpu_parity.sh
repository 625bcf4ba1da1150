#!/usr/bin/env bash
# GPU/CPU table parity on a list of grids: builds each grid with
# `--backend gpu` and `--backend cpu`, prints the build summaries and
# `omnisynth diff --json`. Usage: scripts/gpu_parity.sh [OUTDIR] [R,N,M ...]
# (defaults: a temporary directory and the grids of issue 11).
set -euo pipefail
bin=${OMNISYNTH:-target/release/omnisynth}
out=${1:-$(mktemp -d)}
shift || true
grids=("$@")
[ ${#grids[@]} -gt 0 ] || grids=(3,24,24 6,16,18 12,8,8 12,16,12 8,12,10 12,24,16)
mkdir -p "$out"
for g in "${grids[@]}"; do
  IFS=, read -r r n m <<<"$g"
  for b in gpu cpu; do
    echo "== extent $r, $n xy cells, $m heading cells: $b"
    "$bin" build --out "$out/$b-$r-$n-$m.omt" --extent "$r" --xy-cells "$n" --theta-cells "$m" --backend "$b" 2>&1 | grep -v '^using'
  done
  echo "== diff gpu cpu $g: $("$bin" diff --json "$out/gpu-$r-$n-$m.omt" "$out/cpu-$r-$n-$m.omt")"
done
