#!/usr/bin/env bash
# Runs each parser's libFuzzer harness (tests/fuzz/) for FUZZ_SECONDS
# (default 60) from its seed corpus, in a scratch copy so that the
# repository's corpus stays as committed. A crash stops the run, prints the
# input's path, and belongs in tests/fuzz/regressions/NAME/ once fixed.
# Usage: scripts/fuzz.sh [BUILD_DIR]   (a build with -DCATRA_FUZZ=ON;
# scripts/sanitize.sh makes build-sanitize/).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-sanitize}
seconds=${FUZZ_SECONDS:-60}
harnesses=(eye prototype study photometer_csv maps_json quest_spec)

# Builds the harnesses alone when the build folder lacks them (a CI stage of
# its own: clang, build type Sanitize, -DCATRA_FUZZ=ON).
./scripts/install-deps.sh --sanitizers
targets=()
for h in "${harnesses[@]}"; do targets+=("catra_fuzz_$h"); done
if [ ! -f "$build/CMakeCache.txt" ]; then
  mkdir -p "$build"
  CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Sanitize -DCATRA_FUZZ=ON >"$build/configure.log" 2>&1 ||
    { cat "$build/configure.log" >&2; exit 1; }
fi
echo "catra: building the fuzzing harnesses in $build" >&2
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}" >"$build/fuzz-build.log" 2>&1 ||
  { tail -50 "$build/fuzz-build.log" >&2; echo "catra: building the harnesses failed" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
printf '%-16s %10s %8s %s\n' harness inputs seconds corpus >&2
for name in "${harnesses[@]}"; do
  dir=tests/fuzz/corpus/$name/
  bin=$build/tests/fuzz/catra_fuzz_$name
  [ -x "$bin" ] || { echo "catra: $bin is missing (build with -DCATRA_FUZZ=ON)" >&2; exit 1; }
  mkdir -p "$work/$name" "$work/$name-crash"
  cp "$dir"* "$work/$name/"
  log=$work/$name.log
  # -max_len: the largest seed is a maps.json of ~110 KB; -timeout: one input
  # taking 10 s is a hang; -rss_limit_mb: 2 GB is a runaway allocation.
  if ! "$bin" "$work/$name" -max_total_time="$seconds" -max_len=131072 -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$work/$name-crash/" -print_final_stats=1 >"$log" 2>&1; then
    tail -60 "$log" >&2
    mkdir -p fuzz-crashes && cp "$work/$name-crash/"* fuzz-crashes/ 2>/dev/null || true
    echo "catra: fuzzing $name failed; the input is in fuzz-crashes/" >&2
    exit 1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  printf '%-16s %10s %8s %s\n' "$name" "$runs" "$seconds" "$(ls "$work/$name" | wc -l) files" >&2
done
