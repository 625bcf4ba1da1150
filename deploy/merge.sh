#!/bin/sh
# Merge the N shards that build-shard.sh wrote into one table, check it, and
# (with REFERENCE set: a single build of the same grid, for small test runs)
# check that it holds the same records, node for node.
#
# Environment: SHARDS, OUT_DIR, OMNISYNTH as for build-shard.sh;
#   TABLE       the merged table (default: $OUT_DIR/table.omt)
#   REFERENCE   optional: a table to compare with (`omnisynth diff`)
set -eu
: "${SHARDS:?set SHARDS to the number of shards}"
OUT_DIR=${OUT_DIR:-shards}
OMNISYNTH=${OMNISYNTH:-omnisynth}
TABLE=${TABLE:-$OUT_DIR/table.omt}
PARTS=""
K=0
while [ "$K" -lt "$SHARDS" ]; do
    PART="$OUT_DIR/shard-$K-of-$SHARDS.omt"
    [ -f "$PART" ] || { echo "error: shard $K of $SHARDS is missing: $PART" >&2; exit 1; }
    PARTS="$PARTS $PART"
    K=$((K + 1))
done
# shellcheck disable=SC2086
"$OMNISYNTH" merge $PARTS --out "$TABLE" --quiet
"$OMNISYNTH" info "$TABLE" >/dev/null
if [ -n "${REFERENCE:-}" ]; then
    REPORT=$("$OMNISYNTH" diff "$REFERENCE" "$TABLE")
    echo "$REPORT"
    echo "$REPORT" | grep -q "^records differing 0$" || {
        echo "error: $TABLE differs from $REFERENCE" >&2
        exit 1
    }
fi
echo "merged $SHARDS shards -> $TABLE"
