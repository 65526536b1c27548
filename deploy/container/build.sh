#!/usr/bin/env bash
# Builds the GTOS container image from the Debian package with podman (deploy/container/Containerfile).
#
#   bash deploy/container/build.sh [--deb FILE] [--base IMAGE] [--tag TAG] [-- PODMAN_BUILD_ARGS...]
#
#   --deb   the package (default: build-pkg/gtos_*_amd64.deb, made by deploy/package.sh if missing)
#   --base  the Debian bookworm image to start from (default docker.io/library/debian:bookworm-slim;
#           the tests use one made with debootstrap, no registry)
#   --tag   the image's name (default gtos:<the package's version>, as deploy/k8s/gtos.yaml names it)
# Push it where your cluster pulls from:
#   podman tag gtos:0.1.0 REGISTRY/gtos:0.1.0 && podman push REGISTRY/gtos:0.1.0
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
deb="" base="" tag=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --deb) deb=$2; shift 2 ;;
    --base) base=$2; shift 2 ;;
    --tag) tag=$2; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "build.sh: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
command -v podman >/dev/null || { echo "build.sh: podman is not installed (apt-get install podman)" >&2; exit 1; }
if [[ -z $deb ]]; then
  deb=$(ls "$here"/../../build-pkg/gtos_*_amd64.deb 2>/dev/null | head -n 1 || true)
  [[ -n $deb ]] || deb=$(bash "$here/../package.sh")
fi
[[ -f $deb ]] || { echo "build.sh: $deb: no such package (bash deploy/package.sh makes it)" >&2; exit 1; }
version=$(dpkg-deb -f "$deb" Version)
tag=${tag:-gtos:$version}
ctx=$(mktemp -d "${TMPDIR:-/tmp}/gtos-image.XXXXXX")
trap 'rm -rf "$ctx"' EXIT
cp "$deb" "$ctx/gtos_${version}_amd64.deb"
podman build -f "$here/Containerfile" ${base:+--build-arg BASE="$base"} -t "$tag" "$@" "$ctx" >&2
echo "$tag"
