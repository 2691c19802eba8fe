#!/usr/bin/env bash
# What accuracy costs: render time and RMS error against a 1024-sample reference (32x32) for
# PixelSamples 1x1 .. 8x8, on the motion-blurred figure 6 and the defocused figure 4; then what
# GeometricApproximation motionfactor / focusfactor trade. Prints Markdown tables.
set -euo pipefail
cd "$(dirname "$0")/.."
pen="$PWD/build/penumbra"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp scenes/paper/*.rib scenes/paper/wood.ppm "$work/"
cd "$work"

render() {  # scene samples factor out -> prints seconds
    local scene=$1 n=$2 factor=$3 out=$4
    sed -e "s/^PixelSamples .*/PixelSamples $n $n/" \
        -e "s/^Display .*/Display \"$out\" \"openexr\" \"rgba\"/" \
        -e "s/^WorldBegin/WorldBegin\nGeometricApproximation \"motionfactor\" $factor\nGeometricApproximation \"focusfactor\" $factor/" \
        "$scene.rib" > run.rib
    "$pen" --quiet --stats stats.json run.rib
    python3 -c "import json; print('%.2f' % json.load(open('stats.json'))['frames'][0]['time_s']['total'])"
}
rms() { oiiotool "$1" "$2" --diff 2>&1 | awk '/RMS error/ {print $4}'; }

for scene in fig6_balls_in_motion fig4_depth_of_field; do
    render "$scene" 32 0 ref.exr > /dev/null
    echo "### $scene (reference: 32x32 samples, no coarsening)"
    echo
    echo "| PixelSamples | time (s) | RMS error |"
    echo "|---|---|---|"
    for n in 1 2 3 4 6 8; do
        t=$(render "$scene" $n 1 img.exr)
        echo "| ${n}x${n} | $t | $(rms img.exr ref.exr) |"
    done
    echo
    echo "| 4x4, factor | time (s) | RMS error | micropolygons |"
    echo "|---|---|---|---|"
    for f in 0 1 2; do
        t=$(render "$scene" 4 $f img.exr)
        mp=$(python3 -c "import json; print(json.load(open('stats.json'))['frames'][0]['counts']['micropolygons'])")
        echo "| $f | $t | $(rms img.exr ref.exr) | $mp |"
    done
    echo
done
