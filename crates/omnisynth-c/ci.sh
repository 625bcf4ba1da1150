#!/usr/bin/env bash
# CI for the C ABI and the OMPL example; .ci/run calls it after `cargo test`.
#
#  1. installs what is missing (cc, g++, cmake, valgrind, libompl-dev);
#  2. builds the static library (cargo build --release -p omnisynth-c);
#  3. compiles tests/c/test_omnisynth.c with -std=c11 -Wall -Wextra -Werror
#     and runs it under valgrind: any invalid read/write or a definite or
#     indirect leak fails (Rust's std and rayon keep "still reachable" and
#     thread-stack "possibly lost" blocks, which do not count);
#  4. builds examples/ompl with CMake and runs its test through ctest;
#  5. configures examples/ros2 without ROS (ament_cmake absent: its ROS-free
#     demo of the node's planning code) and runs the demo's test.
# Exits non-zero on any failure.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
cd "$root"

missing=()
command -v cc >/dev/null 2>&1 || missing+=(gcc)
command -v g++ >/dev/null 2>&1 || missing+=(g++)
command -v cmake >/dev/null 2>&1 || missing+=(cmake)
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
command -v make >/dev/null 2>&1 || missing+=(make)
[ -f /usr/share/ompl/cmake/omplConfig.cmake ] || missing+=(libompl-dev)
if [ ${#missing[@]} -gt 0 ]; then
    echo "ci.sh: installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends "${missing[@]}" ||
        { apt-get update && apt-get install -y --no-install-recommends "${missing[@]}"; }
fi

echo "== cargo build --release -p omnisynth-c"
cargo build --release -p omnisynth-c
target_dir=$(cargo metadata --format-version 1 --no-deps | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
lib="$target_dir/release/libomnisynth_c.a"
[ -f "$lib" ] || { echo "ci.sh: $lib was not built" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "== C test program (cc -std=c11 -Wall -Wextra -Werror) under valgrind"
cc -std=c11 -Wall -Wextra -Werror -O1 -g -I"$here/include" "$here/tests/c/test_omnisynth.c" "$lib" \
    -lpthread -ldl -lm -o "$work/test_omnisynth"
mkdir -p "$work/scratch"
if ! valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
    "$work/test_omnisynth" "$root/tables/default.omt" "$work/scratch" >"$work/valgrind.log" 2>&1; then
    cat "$work/valgrind.log"
    echo "ci.sh: the C test failed under valgrind" >&2
    exit 1
fi
grep -E "passed, [0-9]+ failed|ERROR SUMMARY|(definitely|indirectly|possibly) lost:|still reachable:" \
    "$work/valgrind.log" | sed 's/^==[0-9]*== *//'

echo "== OMPL example (CMake)"
CARGO_TARGET_DIR="$target_dir" cmake -S "$root/examples/ompl" -B "$work/ompl" -DCMAKE_BUILD_TYPE=Release
CARGO_TARGET_DIR="$target_dir" cmake --build "$work/ompl" -j"$(nproc)"
(cd "$work/ompl" && ctest --output-on-failure -V)

echo "== ROS 2 example without ROS (CMake: the planning code and its demo)"
CARGO_TARGET_DIR="$target_dir" cmake -S "$root/examples/ros2" -B "$work/ros2" -DCMAKE_BUILD_TYPE=Release
CARGO_TARGET_DIR="$target_dir" cmake --build "$work/ros2" -j"$(nproc)"
(cd "$work/ros2" && ctest --output-on-failure)
echo "ci.sh: C ABI, OMPL and ROS 2 examples OK"
