#!/usr/bin/env bash
# Installs the build into a fresh prefix and builds and runs a consumer
# project against it (issue 15: "a consumer project builds and runs against
# an installed catra"), and with PYTHON = python imports the installed
# bindings from the prefix. Usage: run_consumer.sh BUILD_DIR WORK_DIR [python|no-python]
set -euo pipefail
build="$1"
work="$2"
python="${3:-no-python}"
here="$(cd "$(dirname "$0")" && pwd)"
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -x "$work/prefix/bin/catra"
"$work/prefix/bin/catra" --version
test -f "$work/prefix/include/catra/planner/grid_posterior.h"
cmake -S "$here/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/build" -j2 > "$work/build.log"
"$work/build/quest_consumer"
"$work/build/engine_consumer"
if [ "$python" = python ]; then
  site="$(ls -d "$work"/prefix/lib/python3*/dist-packages)"
  test -f "$site/catra/__init__.py"
  (cd "$work" && PYTHONPATH="$site" PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 -c "import catra; print('import catra:', catra.__version__, catra.__file__)")
fi
