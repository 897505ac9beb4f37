#!/usr/bin/env bash
# Configures and builds heliodrone in build/ (Release). Installs dependencies first.
#
#   bash scripts/build.sh               # everything: library, program, tests, fuzzer, benchmarks, module
#   bash scripts/build.sh heliodrone    # only these targets (scripts/run.sh: the program and its library)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
build_dir=${HELIODRONE_BUILD_DIR:-$root/build}
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE:-Release} >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build_dir" -j "$jobs" "${targets[@]}" -- --no-print-directory >&2
