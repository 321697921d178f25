#!/usr/bin/env bash
# Quick start 1: a simulated screening session on the built-in default eye
# with the `phone` prototype, end to end. Extra arguments go to `catra screen`
# (e.g. --prototype dual_lcd, --eye FILE, --seed N).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
exec ./build/apps/catra screen --prototype phone --out catra-out/quickstart --force "$@"
