#!/usr/bin/env bash
# CI stage after the tests (issue 12): one clang build, type Sanitize
# (AddressSanitizer + UndefinedBehaviorSanitizer, every finding fatal) with
# the libFuzzer harnesses, into build-sanitize/; then
#   1. the test suite under the sanitizers (ctest, as scripts/test.sh), less
#      the tests labelled plain_only (tests/slow_tests.txt: slow end-to-end
#      runs whose code paths faster tests reach too, so that under the
#      sanitizers they would only repeat the plain stage more slowly);
#   2. each parser's libFuzzer harness for FUZZ_SECONDS (default 60) from its
#      seed corpus (scripts/fuzz.sh).
# Usage: scripts/sanitize.sh [--full | --tsan]
#   --full   every test under the sanitizers, plain_only ones too (about 5
#            minutes more on 2 cores: 600 s of test time, 2.4 times the plain
#            stage's; for a bigger machine, or before a release)
#   --tsan   ThreadSanitizer, which needs a build of its own: builds
#            build-tsan/ and runs the study runner's tests (threads and MPI)
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
  ""|--full|--tsan) ;;
  -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
  *) echo "catra: scripts/sanitize.sh: unknown option ${1} (--full, --tsan or none)" >&2; exit 2 ;;
esac
./scripts/install-deps.sh --sanitizers
root=$(pwd)

tsan=0
[ "${1:-}" = "--tsan" ] && tsan=1
# What the stage leaves out: nothing with --full.
skip=(-LE plain_only)
[ "${1:-}" = "--full" ] && skip=()
if [ $tsan = 1 ]; then
  build=build-tsan
  flags=(-DCMAKE_BUILD_TYPE=Sanitize -DCATRA_TSAN=ON)
else
  build=build-sanitize
  flags=(-DCMAKE_BUILD_TYPE=Sanitize -DCATRA_FUZZ=ON)
fi
mkdir -p "$build"
log=$build/build.log
if [ ! -f "$build/CMakeCache.txt" ]; then
  if ! CC=clang CXX=clang++ cmake -S . -B "$build" "${flags[@]}" >"$log" 2>&1; then
    cat "$log" >&2
    echo "catra: configuring $build failed (log: $log)" >&2
    exit 1
  fi
fi
# What the checks run, not the benchmarks: catra, the test suite and the
# fuzzing harnesses with their replay drivers.
targets=(catra catra_planner_tests catra_engine_tests catra_observers_tests catra_render_tests catra_report_tests catra_display_tests catra_studies_tests catra_apps_tests)
if [ $tsan = 0 ]; then
  for h in eye prototype study photometer_csv maps_json quest_spec; do
    targets+=("catra_fuzz_$h" "catra_fuzz_replay_$h")
  done
fi
echo "catra: building $build (clang, sanitizers)" >&2
started=$SECONDS
if ! cmake --build "$build" -j"$(nproc)" --target "${targets[@]}" >"$log" 2>&1; then
  tail -50 "$log" >&2
  echo "catra: the sanitizer build failed (log: $log)" >&2
  exit 1
fi
echo "catra: $build built in $((SECONDS - started)) s" >&2

# Every finding ends the test that made it.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# TSan: reports from inside Debian's uninstrumented Open MPI and OpenImageIO
# are suppressed by module (tests/sanitizers/tsan.supp says why).
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/tests/sanitizers/tsan.supp"
# Leaks are checked in every test but those whose processes load the Mesa GL
# drivers or Open MPI: both keep allocations past exit from plugins they have
# already unloaded, so LeakSanitizer can neither attribute nor suppress them.
# Those tests still run under ASan (memory errors) and UBSan.
foreign='^(OffscreenPresenter|WindowPresenter|WindowSession|ThroughDisplaySession|DisplayCli|PersonSession)\.|ReferenceFrames\.|Mpi'

run_ctest() {
  if [ -n "${DISPLAY:-}" ]; then
    ctest --output-on-failure -j"$(nproc)" --timeout 1500 "$@"
  else
    xvfb-run -a -s "-screen 0 1920x1200x24 -noreset" ctest --output-on-failure -j"$(nproc)" --timeout 1500 "$@"
  fi
}

cd "$build"
if [ $tsan = 1 ]; then
  run_ctest -R '^Study\.'
  exit 0
fi
started=$SECONDS
run_ctest -E "$foreign" "${skip[@]}"
ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" run_ctest -R "$foreign" "${skip[@]}"
echo "catra: the tests under the sanitizers took $((SECONDS - started)) s" >&2
cd "$root"
started=$SECONDS
./scripts/fuzz.sh "$build"
echo "catra: fuzzing took $((SECONDS - started)) s" >&2
