#!/usr/bin/env bash
# Builds catra (scripts/build.sh) and its Debian package with CPack
# (cmake/package.cmake): prints the path of build/catra_<version>_<arch>.deb.
# Install it with `apt-get install ./build/catra_*.deb` (apt fetches what it
# depends on); `catra --version` then prints the version of this build.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
cd build
rm -f catra_*.deb
cpack -G DEB > cpack.log 2>&1 || { tail -30 cpack.log >&2; echo "catra: cpack failed (log: build/cpack.log)" >&2; exit 1; }
ls "$PWD"/catra_*.deb
