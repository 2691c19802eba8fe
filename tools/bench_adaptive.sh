#!/usr/bin/env bash
# Uniform against adaptive sampling (PixelVariance): samples per pixel, render time and RMS
# error against a 32x32-sample reference (another seed), on the defocused edge of tests/adaptive_test.cpp,
# figure 6 (motion) and figure 7 (area lights) at half size, all with the Sobol sampler.
# Prints Markdown.
# Usage: [SCENES="edge ..."] tools/bench_adaptive.sh [hider]   (hidden, the default, or raytrace)
set -euo pipefail
cd "$(dirname "$0")/.."
pen="$PWD/build/penumbra"
hider=${1:-hidden}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp scenes/paper/fig6_balls_in_motion.rib scenes/paper/fig7_paper_clip.rib "$work/"
cd "$work"
cat > edge.rib <<'EOF'
Format 256 48 1
PixelSamples 4 4
PixelFilter "box" 1 1
Projection "perspective" "fov" [20]
DepthOfField 1 0.4 2
Display "edge.exr" "openexr" "rgba"
WorldBegin
Surface "constant"
Polygon "P" [0 -10 5  10 -10 5  10 10 5  0 10 5]
WorldEnd
EOF

# render SCENE SAMPLING OUT: SAMPLING replaces PixelSamples (and may add PixelVariance);
# prints "samples-per-pixel seconds".
render() {
    local scene=$1 sampling=$2 out=$3
    awk -v s="$sampling" -v out="$out" -v hider="$hider" -v half="$half" '
        /^PixelSamples/ { n = split(s, lines, ";"); for (i = 1; i <= n; ++i) print lines[i]; next }
        /^Display/ { print "Display \"" out "\" \"openexr\" \"rgba\""; next }
        /^Format/ && half { print "Format", $2 / 2, $3 / 2, $4; next }
        /^WorldBegin/ { print "Hider \"" hider "\" \"string sampler\" \"sobol\"" }
        { print }' "$scene.rib" > run.rib
    "$pen" --quiet --stats stats.json ${seed:+--seed $seed} run.rib
    python3 - <<'PY'
import json
f = json.load(open("stats.json"))["frames"][0]
print(f["counts"]["samples"], f["time_s"]["total"])
PY
}
rms() { "$pen" compare --json "$1" "$2" | python3 -c "import json, sys; print('%.5f' % json.load(sys.stdin)['rmse'])"; }

for scene in ${SCENES:-edge fig6_balls_in_motion fig7_paper_clip}; do
    half=$([ "$scene" = edge ] || echo 1)  # the figures at half their size, to keep it short
    # Another seed: the Sobol samples of a lower count are a prefix of the reference's own.
    seed=7 render "$scene" "PixelSamples 32 32" ref.exr > /dev/null
    px=$(python3 -c "import json; f = json.load(open('stats.json'))['frames'][0]; print(f['counts']['samples'] // 1024)")
    echo "### $scene ($hider; reference 32x32 samples)"
    echo
    echo "| sampling | samples/pixel | time (s) | RMS error |"
    echo "|---|---|---|---|"
    for sampling in "PixelSamples 2 2" "PixelSamples 4 4" "PixelSamples 8 8" "PixelSamples 16 16" \
        "PixelSamples 4 4;PixelVariance 1e-3" "PixelSamples 4 4;PixelVariance 1e-4" \
        "PixelSamples 4 4;PixelVariance 3.6e-5" "PixelSamples 4 4;PixelVariance 1e-5"; do
        read -r samples seconds < <(render "$scene" "$sampling" img.exr)
        spp=$(python3 -c "print('%.1f' % ($samples / $px))")
        echo "| ${sampling//;/, } | $spp | $seconds | $(rms img.exr ref.exr) |"
    done
    echo
done
