#!/usr/bin/env bash
# Builds heliodrone with AddressSanitizer and UndefinedBehaviorSanitizer (float-cast-overflow
# included: CMakeLists.txt, HELIODRONE_SANITIZE) in its own folder, build-sanitize/, and runs the
# whole suite under them, the mutation fuzzer and the sanitizer demonstrations included. Any
# report ends the process that made it (no recovery), so it fails the test it came from.
#
#   bash scripts/sanitize.sh            # build and run everything
#   bash scripts/sanitize.sh --quick    # leave out the slowest agreement tests (CI; see below)
#   bash scripts/sanitize.sh -R Fuzz    # extra arguments go to ctest
#
# HELIODRONE_SANITIZE_BUILD_DIR moves the build folder; HELIODRONE_FUZZ_CASES sets the fuzz cases
# (default 500, as in the normal suite).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
build_dir=${HELIODRONE_SANITIZE_BUILD_DIR:-$root/build-sanitize}
jobs=$(nproc 2>/dev/null || echo 2)
# --quick leaves out the tests that take 15 s and more under the sanitizers (23 tests, 57 % of the
# sanitized suite's CPU time): agreement checks of the branch-and-bound, the fronts and the
# sensitivities against enumeration and finite differences on larger instances, and the Bonmin
# baseline. The code they run is also run by faster tests that stay in (the 200 random instances, the
# thesis fronts, the sensitivity CLI tests); the normal suite runs them all.
slow='^(BonminBaseline\.|SensitivityFlightModels\.|DataAndMotor/DesignFrontModels\.|SensitivityCli\.TheDataPropulsion'
slow+='|ParetoJob\.AFrontUnderTheDataPropulsion|DesignFront\.DefaultOptionsGiveEveryPoint|TopN\.BranchAndBoundLists'
slow+='|CruiseRange\.BranchAndBoundAgrees|ValidateCli\.TablesJson|Resolve\.TheObjectiveAndLimitsFastPath'
slow+='|Plants/PlantFormulation\.MainJobMeetsThePeriodWithTheFewestDrones/woomera)'
quick=0
if [ "${1:-}" = "--quick" ]; then
  quick=1
  shift
fi
# -O1 with line tables: readable stacks (file:line) at a third of -O0's run time; full debug
# information (-g) adds compile and link time for variables a sanitizer report does not show.
# No benchmarks and no Python module (an uninstrumented python3 cannot load an instrumented one).
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DHELIODRONE_SANITIZE=ON -DHELIODRONE_BUILD_BENCHMARKS=OFF -DHELIODRONE_BUILD_PYTHON=OFF \
  -DHELIODRONE_FUZZ_CASES="${HELIODRONE_FUZZ_CASES:-500}" >/dev/null
cmake --build "$build_dir" -j "$jobs" -- --no-print-directory >&2
# Reports to stderr with a stack; leaks checked at exit; a report's exit status is not 1 (which
# the program uses for I/O failures), so nothing can pass one off as an ordinary failure.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=1:exitcode=86:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:+$UBSAN_OPTIONS:}print_stacktrace=1:halt_on_error=1:exitcode=87"
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$root/scripts/sanitize-lsan.supp"
cd "$build_dir"
# Left out: the MPI test (OpenMPI's runtime is not built for the sanitizers; the normal suite runs
# it); with --quick, the slow ones above.
exclude='^(BatchCli\.Mpi|Python\.)'
if [ "$quick" = 1 ]; then exclude="$exclude|$slow"; fi
ctest --output-on-failure -j "$jobs" --timeout 1800 -E "$exclude" "$@"
