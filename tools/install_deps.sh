#!/bin/sh
# Installs the Debian packages sphdem needs, only those missing.
#   tools/install_deps.sh             build and test: compilers' libraries, h5py; clang with libFuzzer and libomp (make fuzz, and its short run in make test)
#   tools/install_deps.sh --validate  also ParaView (for make validate)
# Python tools run on /usr/bin/python3 with Debian's python3-* packages
# (the first python3 on PATH may be a separate build that cannot see them).
set -eu
pkgs="gcc make pkg-config libgsl-dev libhdf5-dev libcjson-dev libcmocka-dev python3 python3-numpy python3-h5py python3-matplotlib clang libclang-rt-14-dev libomp-14-dev"
if [ "${1:-}" = "--validate" ]; then
  pkgs="paraview python3-paraview xvfb xauth"
fi
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "installing:$missing"
if [ "$(id -u)" -eq 0 ]; then
  SUDO=""
elif command -v sudo >/dev/null 2>&1; then
  SUDO="sudo"
else
  echo "error: packages missing ($missing) and not root; install them with apt-get" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
