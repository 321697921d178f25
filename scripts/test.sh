#!/usr/bin/env bash
# Quick start 2: builds (installing what is missing) and runs the whole test suite.
#
# The window presenter's tests need an X display. Without one (CI, a
# terminal over ssh) the whole ctest run goes under a virtual X server,
# Xvfb, whose one screen is larger than every prototype's layer grid; the
# tests themselves fail rather than skip when there is no display.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
cd build
ctest_command=(ctest --output-on-failure -j"$(nproc)" --timeout 600)
if [ -n "${DISPLAY:-}" ]; then
  "${ctest_command[@]}"
else
  # -a picks a free display number, so that runs side by side do not clash.
  # -noreset: Xvfb otherwise resets when its last client disconnects, and a
  # test process that opens windows in that moment cannot connect.
  xvfb-run -a -s "-screen 0 1920x1200x24 -noreset" "${ctest_command[@]}"
fi
