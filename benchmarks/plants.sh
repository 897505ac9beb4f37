#!/usr/bin/env bash
# The plant formulations end to end: `heliodrone design formulations/plants/NAME.toml`
# for each plant whose layout is present, with wall and CPU seconds and peak memory (GNU time),
# beside the thesis main job (formulations/thesis-heliostat-cleaning.toml, 540 mirrors) run in the same session as the
# baseline. Prints a Markdown table for benchmarks/README.md.
# Usage: benchmarks/plants.sh [BUILD_DIR] [PLANT ...]   (default: build, every plant)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
shift || true
bin="$root/$build/heliodrone"
[ -x "$bin" ] || { echo "no $bin: build the heliodrone target first" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "needs GNU time (/usr/bin/time, Debian package time)" >&2; exit 1; }
plants=("$@")
if [ ${#plants[@]} -eq 0 ]; then
  for f in "$root"/formulations/plants/*.toml; do plants+=("$(basename "$f" .toml)"); done
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() {  # name formulation [args]: one row
  local name=$1 file=$2
  shift 2
  if ! /usr/bin/time -f "%e %U %M" -o "$out/time" "$bin" design "$file" "$@" >"$out/report" 2>"$out/err"; then
    echo "| $name | failed: $(tail -c 200 "$out/err" | tr '\n' ' ') |"
    return
  fi
  read -r wall cpu kb <"$out/time"
  local helio drones stations joint
  helio=$(sed -n 's/^  field: *\([0-9]*\) heliostats.*/\1/p' "$out/report" | head -1)
  drones=$(sed -n 's/^  drones  *\([0-9]*\) .*/\1/p' "$out/report" | head -1)
  stations=$(sed -n 's/^  stations  *\([0-9]*\) .*/\1/p' "$out/report" | head -1)
  joint=$(sed -n 's/^  devices, drones  *\(.*\)/\1/p' "$out/report" | head -1)
  printf "| %s | %s | %s s | %s s | %d MB | %s drones, %s stations | %s |\n" "$name" "$helio" "$wall" "$cpu" \
    $((kb / 1024)) "$drones" "$stations" "${joint:--}"
}
echo "| formulation | heliostats | wall | CPU | peak memory | loop | joint optimum |"
echo "| --- | --- | --- | --- | --- | --- | --- |"
run "thesis-heliostat-cleaning (baseline)" "$root/formulations/thesis-heliostat-cleaning.toml"
for p in "${plants[@]}"; do
  file="$root/formulations/plants/$p.toml"
  layout=$(sed -n 's/^file = "\(.*\)"/\1/p' "$file")
  if [ ! -f "$root/formulations/plants/$layout" ]; then
    echo "| $p | layout absent ($layout): skipped |"
    continue
  fi
  run "$p" "$file"
done
