#!/usr/bin/env bash
# Installs what is missing (scripts/install-deps.sh) and builds catra into
# build/. Quiet when there is nothing to do; on a failure it prints the log.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
mkdir -p build
log=build/build.log
if [ ! -f build/CMakeCache.txt ]; then
  if ! cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$log" 2>&1; then
    cat "$log" >&2
    echo "catra: configuring the build failed (log: $log)" >&2
    exit 1
  fi
fi
if ! cmake --build build -j"$(nproc)" >"$log" 2>&1; then
  cat "$log" >&2
  echo "catra: the build failed (log: $log)" >&2
  exit 1
fi
