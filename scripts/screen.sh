#!/usr/bin/env bash
# Quick start 1: a simulated screening session on the built-in default eye
# with the `phone` prototype, end to end. Extra arguments go to `catra screen`
# (e.g. --prototype dual_lcd, --eye FILE, --seed N). The quick start's own
# --prototype phone and --out catra-out/quickstart --force are passed only
# where the arguments give no --prototype or --out of their own (catra
# refuses an option given twice), and not with --resume, which takes every
# setting from the session's log.
set -euo pipefail
cd "$(dirname "$0")/.."
given() { local a; for a in "${@:2}"; do [[ $a == "$1" || $a == "$1="* ]] && return 0; done; return 1; }
defaults=()
if ! given --resume "$@"; then
  given --prototype "$@" || defaults+=(--prototype phone)
  given --out "$@" || defaults+=(--out catra-out/quickstart --force)
fi
./scripts/build.sh
exec ./build/apps/catra screen "${defaults[@]}" "$@"
