#!/usr/bin/env bash
# Installs what is missing (Debian 12, as root), builds Penumbra, then either renders the
# default scene ("render", the default) or runs the whole test suite ("test").
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-render}"

packages=(build-essential cmake ninja-build pkg-config zlib1g-dev libosd-dev libopenimageio-dev
          openimageio-tools libopenexr-dev libimath-dev libglm-dev catch2 libtbb-dev libembree-dev)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build

case "$mode" in
    render)
        out="$PWD/build/default.png"
        (cd scenes && ../build/penumbra default.rib -o "$out")
        echo "rendered $out"
        ;;
    test)
        ctest --test-dir build --output-on-failure -j "$(nproc)"
        ;;
    *)
        echo "usage: tools/setup.sh [render|test]" >&2
        exit 2
        ;;
esac
