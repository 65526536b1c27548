#!/usr/bin/env bash
# Builds the Debian package gtos_<version>_amd64.deb (CPack, DEB generator; deploy/install.cmake):
# the four programs, the shipped data in /usr/share/gtos, the systemd units (installed disabled),
# /etc/gtos/gtos.env (a conffile) and the maintainer scripts that make the `gtos` system user.
# Depends are computed from the programs' libraries (dpkg-shlibdeps).
#
#   bash deploy/package.sh [BUILD_DIR]
#
# BUILD_DIR (default build-pkg) is configured once for a package that runs on any x86-64 host
# (-DGTOS_NATIVE=OFF: no -march=native; no tests or benchmarks) and built; an existing one is
# used as configured (the deploy tests package the tested build/). Prints the package's path.
set -euo pipefail
if [[ ${1:-} == -h || ${1:-} == --help ]]; then sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
cd "$(dirname "$0")/.."
dir=${1:-build-pkg}
bash deploy/setup.sh >/dev/null
if [[ ! -f $dir/CMakeCache.txt ]]; then
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGTOS_NATIVE=OFF -DGTOS_BUILD_TESTS=OFF \
    -DGTOS_BUILD_BENCHMARKS=OFF >&2
fi
cmake --build "$dir" -j2 >&2
rm -f "$dir"/gtos_*.deb
(cd "$dir" && cpack -G DEB >cpack.log 2>&1) || { echo "package.sh: cpack failed:" >&2; tail -n 20 "$dir/cpack.log" >&2; exit 1; }
deb=$(ls "$dir"/gtos_*_amd64.deb)
echo "$deb"
