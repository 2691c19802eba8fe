#!/usr/bin/env bash
# Renders one scene of scenes/paper small and quickly (quarter size, 2x2 samples, small maps)
# in a scratch copy, and checks exit 0, the image written, and the passes the scene asks for.
set -euo pipefail
penumbra="$1" paper="$2" scene="$3"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cp "$paper"/*.rib "$paper"/wood.ppm "$scratch/"
cd "$scratch"
sed -E -e 's/^Format ([0-9]+) ([0-9]+) (.*)/echo "Format $((\1 \/ 4)) $((\2 \/ 4)) \3"/e' \
    -e 's/^PixelSamples .*/PixelSamples 2 2/' \
    -e 's/"shadowmapsize" \[[0-9]+\]/"shadowmapsize" [128]/g' \
    -e 's/"mapsize" \[[0-9]+\]/"mapsize" [64]/g' "$scene.rib" > small.rib
"$penumbra" --quiet --stats stats.json small.rib
image=$(grep -o '^Display "[^"]*"' small.rib | sed -E 's/Display "(.*)"/\1/')
[ -s "$image" ] || { echo "missing display output: $image"; exit 1; }
# Each automatic pass the scene asks for ran.
python3 - "$scene.rib" <<'PY'
import json, sys
rib = open(sys.argv[1]).read()
f = json.load(open("stats.json"))["frames"][0]
if '"shadows" ["on"]' in rib and f["counts"]["shadow_maps"] == 0:
    sys.exit("no shadow maps were rendered")
if '"reflection" "map"' in rib and f["counts"]["reflection_maps"] == 0:
    sys.exit("no reflection map was rendered")
PY
