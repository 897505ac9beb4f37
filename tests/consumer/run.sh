#!/usr/bin/env bash
# Installs the built tree into a scratch prefix, builds the consumer against it, runs it.
# Usage: run.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
work=$build/consumer-test
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
# The library example of docs/library.md (its one ```cpp block), as printed.
mkdir -p "$work/snippet"
awk '/^```cpp$/ {inside = 1; next} /^```$/ {inside = 0} inside' "$source/docs/library.md" > "$work/snippet/main.cpp"
if ! grep -q "int main" "$work/snippet/main.cpp"; then
  echo "docs/library.md has no C++ snippet with a main()" >&2
  exit 1
fi
cmake -S "$source/tests/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DLIBRARY_SNIPPET="$work/snippet/main.cpp" >/dev/null
cmake --build "$work/build" >/dev/null
# The installed headers must not need the source tree.
if grep -rq "$source/src" "$work/build/CMakeFiles/consumer.dir/flags.make"; then
  echo "the consumer build reaches into the source tree" >&2
  exit 1
fi
# Only the public headers are installed: the umbrella, what it reaches, the generated two; no
# internal (the node NLPs' detail, the leaf NLPs, the CLI's) and no source file.
inc=$work/prefix/include/heliodrone
for f in heliodrone.hpp config.hpp export.hpp jobs/design_job.hpp core/options.hpp; do
  [ -f "$inc/$f" ] || { echo "public header $f is not installed" >&2; exit 1; }
done
for f in nlp/nlp_detail.hpp bnb/leaf_nlp.hpp sensitivity/leaf_nlp.hpp cli/command.hpp core/csv.hpp; do
  [ ! -e "$inc/$f" ] || { echo "internal header $f is installed" >&2; exit 1; }
done
if find "$inc" -type f ! -name '*.hpp' | grep -q .; then
  echo "the installed include folder holds files that are not headers" >&2
  exit 1
fi
# The shared library exports the public entry points and hides the internals.
lib=$(find "$work/prefix" -name libheliodrone.so | head -n 1)
exported=$(nm -D --defined-only -C "$lib")
for s in 'heliodrone::load_formulation' 'heliodrone::jobs::DesignJob::create' 'heliodrone::check_option'; do
  grep -q "$s" <<< "$exported" || { echo "$lib does not export $s" >&2; exit 1; }
done
for s in 'heliodrone::nlp::' 'heliodrone::bnb::Problem::build' 'heliodrone::read_design_section'; do
  ! grep -q "$s" <<< "$exported" || { echo "$lib exports the internal $s" >&2; exit 1; }
done
# The snippet names formulations/ relative to the repository root; its last line is the label.
(cd "$source" && "$work/build/library_snippet" > "$work/snippet/out.txt")
if ! tail -n 1 "$work/snippet/out.txt" | grep -q "tmotor-"; then
  echo "the docs/library.md snippet ran but printed no design label" >&2
  exit 1
fi
# The Python module, when the build made one, is installed with the rest and imports from there.
if [ -d "$build/python" ]; then
  module_dir="$work/prefix/lib/python3/dist-packages"
  (cd "$source" && PYTHONPATH="$module_dir" python3 -c "
import heliodrone, sys
assert heliodrone.__file__.startswith('$module_dir'), heliodrone.__file__
d = heliodrone.design('formulations/thesis-40min.toml', explain=False)
sys.exit(0 if d['status'] == 'optimal' else 1)")
fi
"$work/build/consumer" "$source/formulations/thesis-40min.toml"
