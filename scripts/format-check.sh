#!/usr/bin/env bash
# Checks that every C++ file of src/, tests/ and benchmarks/ is as clang-format (.clang-format)
# writes it; prints what differs and fails otherwise. Installs clang-format (Debian 12: 14) first
# when it is missing. To format: the same file list through `clang-format -i`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v clang-format >/dev/null; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "format-check: clang-format is missing; run as root (or install the clang-format package)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq clang-format >/dev/null
fi
cd "$root"
find src tests benchmarks \( -name '*.cpp' -o -name '*.hpp' \) -print0 | sort -z |
  xargs -0 clang-format --dry-run --Werror
