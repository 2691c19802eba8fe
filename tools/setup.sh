#!/usr/bin/env bash
# Installs what is missing (Debian 12, as root), builds Penumbra, then either renders the
# default scene ("render", the default) or runs the whole test suite ("test": the release
# build's tests, then the unit tests and hostile inputs again under AddressSanitizer and
# UndefinedBehaviorSanitizer), or everything, the RIB corpus too, under the sanitizers
# ("sanitize"). ffmpeg makes the sequence previews (tools/movie); slurm-wlm and munge run
# the farm tests on a one-node cluster of this machine (tools/slurm-local, tools/farm); python3-matplotlib draws
# the plots of penumbra accuracy --plot.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-render}"

packages=(build-essential cmake ninja-build pkg-config zlib1g-dev libosd-dev libopenimageio-dev
          openimageio-tools libopenexr-dev libimath-dev libpng-dev libtiff-dev libglm-dev catch2
          libtbb-dev libembree-dev libxsimd-dev libmcpp-dev ffmpeg slurm-wlm munge bc python3
          python3-matplotlib)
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

# The sanitizer build lives beside the release one; a report anywhere fails the test.
sanitized() {
    cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DPENUMBRA_SANITIZE=address,undefined > /dev/null
    cmake --build build-sanitize
    export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
    ctest --test-dir build-sanitize --output-on-failure -j "$(nproc)" "$@"
}

if [ "$mode" != sanitize ]; then
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build build
fi

case "$mode" in
    render)
        out="$PWD/build/default.png"
        (cd scenes && ../build/penumbra default.rib -o "$out")
        echo "rendered $out"
        ;;
    test)
        ctest --test-dir build --output-on-failure -j "$(nproc)"
        sanitized -E '^(corpus|paper|cli:farm):'
        ;;
    sanitize)
        sanitized
        ;;
    *)
        echo "usage: tools/setup.sh [render|test|sanitize]" >&2
        exit 2
        ;;
esac
