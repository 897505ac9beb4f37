#!/usr/bin/env bash
# Sets up, builds and runs heliodrone. With no arguments: the main job on the shipped
# default formulation and catalogue. Any arguments are passed to the program.
# Builds the program and its library only (the tests, fuzzer, benchmarks and Python module are
# scripts/test.sh's), so a first run on a fresh clone is a few minutes.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh" heliodrone >/dev/null
cd "$root"
exec "${HELIODRONE_BUILD_DIR:-$root/build}/heliodrone" "$@"
