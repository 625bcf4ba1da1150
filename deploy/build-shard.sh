#!/bin/sh
# Build one shard of an omnisynth table, resumably: the task of a Slurm job
# array (SLURM_ARRAY_TASK_ID) or of a Kubernetes Indexed Job
# (JOB_COMPLETION_INDEX). A task that is killed or pre-empted and run again
# continues its shard from the last checkpoint (--resume), and the shard is
# the same, byte for byte, as an uninterrupted build's.
#
# Environment:
#   SHARDS      number of shards N (required; the job has N tasks, 0..N-1)
#   OUT_DIR     directory of the shard files (default: ./shards); shared by all tasks
#   GRID_ARGS   the grid (default: --extent 12 --xy-cells 1200 --theta-cells 720)
#   BACKEND     cpu, gpu or auto (default: auto)
#   OMNISYNTH   the omnisynth binary (default: omnisynth on PATH)
# Writes $OUT_DIR/shard-K-of-N.omt. See deploy/README.md.
set -eu
: "${SHARDS:?set SHARDS to the number of shards}"
OUT_DIR=${OUT_DIR:-shards}
GRID_ARGS=${GRID_ARGS:---extent 12 --xy-cells 1200 --theta-cells 720}
BACKEND=${BACKEND:-auto}
OMNISYNTH=${OMNISYNTH:-omnisynth}
K=${SLURM_ARRAY_TASK_ID:-${JOB_COMPLETION_INDEX:?set SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX}}
mkdir -p "$OUT_DIR"
# GRID_ARGS is split into words on purpose.
# shellcheck disable=SC2086
exec "$OMNISYNTH" build --out "$OUT_DIR/shard-$K-of-$SHARDS.omt" $GRID_ARGS \
    --backend "$BACKEND" --shard "$K/$SHARDS" --resume --quiet
