#!/usr/bin/env bash
# Installs the Debian 12 packages catra builds with (../shared/notes/toolchain.md).
# Idempotent and quiet: it does nothing, and prints nothing, when every package
# is already there. Needs root (or sudo) only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libsqlite3-dev libgtest-dev libbenchmark-dev libssl-dev
  libceres-dev libeigen3-dev libglm-dev libboost-math-dev
  libopenimageio-dev openimageio-tools
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev
  libglfw3-dev libfftw3-dev libopenmpi-dev openmpi-bin
  # The presenters (display/): GL and EGL headers (libglvnd), Mesa's software
  # drivers for them, and an X server for the window tests (scripts/test.sh).
  libgl-dev libegl-dev libopengl-dev libgl1-mesa-dri libglx-mesa0 libegl-mesa0
  xvfb xauth xdotool
  gnuplot-nox fonts-dejavu-core python3
  # The Python bindings (python/): pybind11 and the headers of Debian's
  # python3; numpy for their arrays; questplus, the reference they replay
  # Watson's examples against (tests/python/).
  pybind11-dev python3-dev python3-numpy python3-questplus
  # catra report: headless Chromium prints the page to PDF and screenshots it
  # (tests/apps/report_*); poppler's pdftoppm turns the PDF into pictures.
  chromium poppler-utils
)
# scripts/sanitize.sh and scripts/fuzz.sh: clang with its sanitizer and
# libFuzzer runtimes, and llvm-symbolizer for readable reports.
if [ "${1:-}" = "--sanitizers" ]; then
  packages+=(clang libclang-rt-14-dev llvm-14)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "catra: installing ${#missing[@]} missing Debian packages: ${missing[*]}" >&2
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get -o DPkg::Lock::Timeout=600 update -qq >/dev/null
$sudo apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "catra: packages installed" >&2
