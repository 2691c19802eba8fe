#!/usr/bin/env bash
# tools/docs_images.sh [--all] [PENUMBRA]: re-renders the docs' plain pictures (docs/images/)
# from their scenes and corpus files, in scratch copies, resized to the docs' sizes. The paper
# figures and the comparison pictures come from tools/render_paper_scene.sh and penumbra compare.
# --all then regenerates every other figure the docs hold, so none is left stale: the accuracy
# plots (tools/accuracy_plots.sh), the approximation tables (tools/approximations.sh --docs) and
# the benchmark tables from bench/history (tools/bench --docs-only; run tools/bench for new rows).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
all=""
if [ "${1:-}" = --all ]; then
    all=1
    shift
fi
pen="$(realpath "${1:-$here/build/penumbra}")"
corpus="$here/../shared/rib-corpus/aqsis"
out="$here/docs/images"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# picture NAME DIR RIB IMAGE SIZE CHANNELS: renders DIR/RIB in a copy of DIR, keeps its IMAGE
# as docs/images/NAME.png.
picture() {
    local name="$1" dir="$2" rib="$3" image="$4" size="$5" channels="$6"
    rm -rf "$work/s" && cp -r "$dir" "$work/s" && chmod -R u+w "$work/s"
    (cd "$work/s/$(dirname "$rib")" && "$pen" --quiet "$(basename "$rib")")
    oiiotool --nosoftwareattrib "$work/s/$(dirname "$rib")/$image" --eraseattrib ".*" --ch "$channels" --resize "$size" \
        -d uint8 -o "$out/$name.png"
    echo "docs/images/$name.png"
}
picture default "$here/scenes" default.rib default.png 640x360 R,G,B,A
picture fan "$here/scenes" fan.rib fan.png 400x300 R,G,B
picture stripes "$here/examples/stripes" stripes.rib stripes.png 480x270 R,G,B
picture spheres_both "$here/scenes" bench/spheres_both.rib spheres_both.png 480x270 R,G,B
picture subdiv_torus "$here/scenes" bench/subdiv_torus.rib subdiv_torus.png 480x270 R,G,B
picture bezier "$corpus/examples/features" curves/bezier.rib bezier.tif 360x270 R,G,B
picture bike "$corpus/examples/features" archives/bike.rib bike.tif 360x270 R,G,B
picture creases "$corpus/examples/features" subdivision/creases.rib creases.tif 320x240 R,G,B
picture softshadow "$corpus/examples/features" shadows/softshadow.rib softshadow.tif 320x240 R,G,B
picture vase "$corpus/examples/scenes" vase/vase.rib vase.tif 320x240 R,G,B
picture fisheye "$corpus/examples/scenes" fisheye/scene.rib example.tif 320x240 R,G,B

# The sequence's contact sheet, through tools/movie.
(cd "$work" && "$pen" --quiet --frames 1-6 "$here/scenes/sequence/orbit.rib" &&
    "$here/tools/movie" --frame-numbers --sheet "$work/sheet.png" orbit.000[1-6].exr > /dev/null &&
    oiiotool --nosoftwareattrib "$work/sheet.png" --eraseattrib ".*" -o "$out/orbit_sheet.png")
echo "docs/images/orbit_sheet.png"

# Adaptive sampling on figure 4: the image, and where its samples went (samplecount, magma from
# PixelSamples 4x4 = 16 to the 256 maximum).
(cd "$work" && sed -e 's/^PixelSamples .*/PixelSamples 4 4\nPixelVariance 3.6e-5\nHider "hidden" "string sampler" "sobol"/' \
    -e 's/^Display .*/Display "fig4.png" "png" "rgba"\nDisplay "+fig4_count.exr" "openexr" "float samplecount"/' \
    "$here/scenes/paper/fig4_depth_of_field.rib" > fig4_adaptive.rib &&
    "$pen" --quiet fig4_adaptive.rib &&
    oiiotool --nosoftwareattrib fig4.png --eraseattrib ".*" --ch R,G,B --resize 320x240 -d uint8 \
        -o "$out/fig4_adaptive.png" &&
    oiiotool --nosoftwareattrib fig4_count.exr --ch 0 --subc 16 --divc 240 --clamp:min=0:max=1 \
        --colormap magma --resize 320x240 -d uint8 -o "$out/fig4_samplecount.png")
echo "docs/images/fig4_adaptive.png docs/images/fig4_samplecount.png"

if [ -n "$all" ]; then
    bash "$here/tools/accuracy_plots.sh" "$pen"
    bash "$here/tools/approximations.sh" --docs "$pen" > /dev/null
    echo "docs/raytrace.md approximation tables"
    "$here/tools/bench" --docs-only
fi
