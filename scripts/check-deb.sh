#!/usr/bin/env bash
# CI's package stage (issue 15): builds the .deb (scripts/package-deb.sh),
# installs it with apt on this machine (apt fetches its dependencies),
# checks that the installed `catra --version` is the build's git version,
# that `python3 -c "import catra"` works, and that the installed CMake
# package is found, then removes the package again. Needs root (or sudo).
set -euo pipefail
cd "$(dirname "$0")/.."
deb="$(./scripts/package-deb.sh | tail -1)"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
echo "catra: installing $deb" >&2
dpkg-deb --info "$deb" | grep -E "^ (Package|Version|Installed-Size|Depends):" >&2
$sudo apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends "$deb" >/dev/null
trap '$sudo apt-get -o DPkg::Lock::Timeout=600 purge -y -qq catra >/dev/null' EXIT
want="$(build/apps/catra --version)"
got="$(/usr/bin/catra --version)"
echo "installed: $got" >&2
if [ "$got" != "$want" ]; then
  echo "catra: the installed catra says \"$got\", the build \"$want\"" >&2
  exit 1
fi
want_git="$(git describe --tags --match 'v[0-9]*' --match '[0-9]*' --dirty --abbrev=7 2>/dev/null || git describe --always --dirty --abbrev=7)"
case "$got" in *"$want_git"*) ;; *) echo "catra: \"$got\" does not carry the git version $want_git" >&2; exit 1 ;; esac
(cd /tmp && PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 -c "import catra; assert catra.__version__ in '''$got''', catra.__version__; print('import catra:', catra.__version__, catra.__file__)")
test -f /usr/lib/x86_64-linux-gnu/cmake/catra/catraConfig.cmake -o -f /usr/lib/cmake/catra/catraConfig.cmake
echo "catra: the package installs and runs" >&2
