#!/usr/bin/env bash
# Batch throughput: the 10 000-case study benchmarks/batch-10000.toml with --jobs 1,
# --jobs 2 and mpirun -n 3 (a manager and 2 workers), beside the one-process-per-case shell loop
# (`heliodrone design --set ...` per case) on SAMPLE cases spread over the same study, in the same
# run, for each node NLP (none: exact bracketing; ipopt). Checks that the shell loop's answers are
# the batch's. Prints cases/s and the ratios; figures go to benchmarks/README.md.
#
#   bash benchmarks/batch_benchmark.sh [BUILD_DIR] [SAMPLE]     (defaults: build, 300)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
sample=${2:-300}
bin="$build/heliodrone"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpiflags=(--oversubscribe)
[ "$(id -u)" -eq 0 ] && mpiflags+=(--allow-run-as-root)

now() { date +%s.%N; }
rate() { python3 -c "import sys; n, a, b = map(float, sys.argv[1:]); print(f'{n / (b - a):.1f}')" "$1" "$2" "$3"; }
cases_of() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['shard']['cases'])" "$1/batch.json"; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
for nlp in none ipopt; do
  study="$work/study-$nlp.toml"
  sed -e "s|^formulation = \"../formulations/|formulation = \"$root/formulations/|" \
      -e "s|^nlp = \"none\".*|nlp = \"$nlp\"|" "$root/benchmarks/batch-10000.toml" > "$study"

  t0=$(now); "$bin" batch "$study" --jobs 1 --out "$work/j1-$nlp" > /dev/null; t1=$(now)
  n=$(cases_of "$work/j1-$nlp")
  j1=$(rate "$n" "$t0" "$t1")
  t0=$(now); "$bin" batch "$study" --jobs 2 --out "$work/j2-$nlp" > /dev/null; t1=$(now)
  j2=$(rate "$n" "$t0" "$t1")
  mpi="-"
  if command -v mpirun > /dev/null && mpirun "${mpiflags[@]}" -n 1 true 2> /dev/null; then
    t0=$(now); mpirun "${mpiflags[@]}" -n 3 "$bin" batch "$study" --out "$work/mpi-$nlp" > /dev/null; t1=$(now)
    mpi=$(rate "$n" "$t0" "$t1")
  fi

  # The shell loop: one process per case, on SAMPLE cases spread over the study.
  python3 - "$work/j1-$nlp/cases.jsonl" "$sample" > "$work/loop-$nlp.args" <<'PY'
import json, shlex, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
step = max(1, len(recs) // int(sys.argv[2]))
for r in recs[::step][: int(sys.argv[2])]:
    print(r["case"], " ".join("--set " + shlex.quote(f"{k}={json.dumps(v)}") for k, v in r["inputs"].items()))
PY
  mkdir -p "$work/loop-$nlp"
  t0=$(now)
  while read -r id sets; do
    eval "\"$bin\" design \"$root/formulations/thesis-40min.toml\" --nlp $nlp --no-explain --format json $sets" \
      > "$work/loop-$nlp/$id.json" || true
  done < "$work/loop-$nlp.args"
  t1=$(now)
  m=$(wc -l < "$work/loop-$nlp.args")
  loop=$(rate "$m" "$t0" "$t1")
  python3 - "$work/j1-$nlp/cases.jsonl" "$work/loop-$nlp" "$work/j2-$nlp/cases.jsonl" <<'PY'
import json, os, sys
recs = {json.loads(l)["case"]: json.loads(l) for l in open(sys.argv[1])}
two = {json.loads(l)["case"]: json.loads(l) for l in open(sys.argv[3])}
bad = sum(1 for c in recs if {k: v for k, v in recs[c].items() if k != "seconds"} != {k: v for k, v in two[c].items() if k != "seconds"})
for f in os.listdir(sys.argv[2]):
    d = json.load(open(os.path.join(sys.argv[2], f)))
    r = recs[int(f.split(".")[0])]
    if (d["status"], d["objective"]["value"]) != (r["status"], r["objective"]["value"]):
        bad += 1
        print("differs:", f, d["status"], r["status"], file=sys.stderr)
print(f"  check: shell loop and --jobs 2 agree with --jobs 1 ({bad} differences)")
PY
  echo "nlp=$nlp: $n cases; cases/s: jobs 1 $j1, jobs 2 $j2, mpirun -n 3 $mpi; shell loop ($m cases) $loop"
  python3 -c "import sys; j1,j2,loop=map(float,sys.argv[1:4]); print(f'  in-process / shell loop {j1/loop:.1f}x (target >= 20), 2 workers / 1 {j2/j1:.2f}x (target >= 1.8)')" "$j1" "$j2" "$loop"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
