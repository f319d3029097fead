#!/bin/sh
# Installs Embree 3 (Debian's libembree-dev) for the bench's baseline: ray tracing the triangle
# meshes with Embree, beside umbra's point-based method.
#
#   scripts/install-embree.sh      # then: cargo run --release --features embree -- bench scanned
set -eu
if [ -e /usr/lib/x86_64-linux-gnu/libembree3.so ] || [ -e /usr/lib/libembree3.so ] || ldconfig -p 2>/dev/null | grep -q 'libembree3.so '; then
    echo "install-embree.sh: libembree3 is installed"
    exit 0
fi
sudo=""
if [ "$(id -u)" != 0 ]; then sudo=sudo; fi
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq libembree-dev
