#!/usr/bin/env bash
# tools/accuracy_plots.sh [PENUMBRA]: the plots of docs/accuracy.md. Runs
# `penumbra accuracy` on figures 4, 6 and 7 of the paper and on figure 4 with PixelVariance (an
# adaptive example, ray traced: REYES's shading floor would hide what adaptive sampling saves),
# each at half size against the default ray-traced reference; writes
# docs/images/accuracy_NAME.png and the reports docs/accuracy/NAME.json, and prints each choice.
# ONLY="fig6 fig7" runs those alone.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
pen="$(realpath "${1:-$here/build/penumbra}")"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$here"/scenes/paper/*.rib "$here"/scenes/paper/wood.ppm "$work/"
mkdir -p "$here/docs/accuracy" "$here/docs/images"
cd "$work"

# sweep NAME SCENE TARGET [SED]: the scene at half size (and SED's changes), swept for rmse TARGET.
sweep() {
    local name="$1" scene="$2" target="$3" edit="${4:-}"
    if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then return; fi
    sed -E -e 's/^Format ([0-9]+) ([0-9]+)/echo "Format $((\1 \/ 2)) $((\2 \/ 2))"/e' \
        ${edit:+-e "$edit"} "$scene.rib" > "$name.rib"
    echo "== $name"
    "$pen" accuracy "$name.rib" --quiet --target-rmse "$target" --json "$here/docs/accuracy/$name.json" \
        --plot "$here/docs/images/accuracy_$name.png" || echo "($name: target $target not met)"
}

sweep fig4 fig4_depth_of_field 0.005
sweep fig6 fig6_balls_in_motion 0.005
sweep fig7 fig7_paper_clip 0.01
sweep fig4_adaptive fig4_depth_of_field 0.001 \
    's/^PixelSamples .*/PixelSamples 4 4\nPixelVariance 3.6e-5\nHider "raytrace" "string sampler" "sobol"/'
