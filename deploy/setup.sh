#!/usr/bin/env bash
# Installs every Debian package GTOS builds, tests or runs with. Idempotent: packages already
# present are left alone, and the package lists are refreshed only when something is missing.
#   bash deploy/setup.sh                  build, run, test (what deploy/demo.sh needs)
#   bash deploy/setup.sh --deploy-tests   also what the deploy tests use (ctest -L deploy: a
#                                         Debian root with debootstrap, containers with podman,
#                                         systemd-analyze); deploy/test.sh passes it
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # DDS: libddsc + headers, and idlc (in cyclonedds-tools, not pulled in by -dev)
  cyclonedds-dev cyclonedds-tools
  # numerics, images, sparse factorization
  libeigen3-dev libopencv-dev libsuitesparse-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # config, json, CLI, logging, job store, hashing, DDS Security material
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libsqlite3-dev sqlite3 libssl-dev openssl
  # integration tests: network namespaces
  iproute2
)
if [[ ${1:-} == --deploy-tests ]]; then
  # tests/deploy: a fresh Debian root (debootstrap), the container image and its containers
  # (podman; runc where crun cannot run here), the units checked with systemd-analyze (systemd)
  PACKAGES+=(debootstrap podman runc systemd util-linux)
elif [[ $# -gt 0 ]]; then
  echo "setup.sh: unknown argument '$1' (--deploy-tests or nothing)" >&2
  exit 2
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
