#!/usr/bin/env bash
# What soft shadows and gloss cost: render time and RMS error of figure 7 (two area lights, a
# glossy table with a reflection map) at 240x180 against a high-sample reference, varying one
# knob at a time: area-light samples, shadow maps per light, map size, gloss samples.
# Prints Markdown tables.
set -euo pipefail
cd "$(dirname "$0")/.."
pen="$PWD/build/penumbra"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp scenes/paper/fig7_paper_clip.rib "$work/"
cd "$work"

# scene light-samples maps map-size gloss-samples out -> prints seconds
render() {
    python3 - $@ <<'PY'
import re, sys
light, maps, size, gloss, out = sys.argv[1:6]
s = open("fig7_paper_clip.rib").read()
s = re.sub(r"^Format .*", "Format 240 180 1", s, flags=re.M)
s = re.sub(r"^PixelSamples .*", "PixelSamples 3 3", s, flags=re.M)
s = re.sub(r"^Display .*", 'Display "%s" "openexr" "rgba"' % out, s, flags=re.M)
s = re.sub(r'("arealight" \d+ "intensity" \S+( "lightcolor" \[[^]]*\])? "samples") \d+', r"\g<1> " + light, s)
s = re.sub(r'"shadowmapcount" \[\d+\]', '"shadowmapcount" [%s]' % maps, s)
s = re.sub(r'"shadowmapsize" \[\d+\]', '"shadowmapsize" [%s]' % size, s)
s = re.sub(r'("roughness" \S+ "samples") \d+', r"\g<1> " + gloss, s)
open("run.rib", "w").write(s)
PY
    "$pen" --quiet --stats stats.json run.rib
    python3 -c "import json; print('%.2f' % json.load(open('stats.json'))['frames'][0]['time_s']['total'])"
}
rms() { oiiotool "$1" "$2" --diff 2>&1 | awk '/RMS error/ {print $4}'; }

# Each table varies one knob against a reference that differs only in that knob, so the error
# is the knob's own; the others stay at their defaults (16 light samples, 16 maps of 512^2,
# 16 gloss samples).
table() {  # title, reference "light maps size gloss", then rows of "label light maps size gloss"
    local title=$1
    local tref
    tref=$(render $2 ref.exr)
    echo "| $title | time (s) | RMS error |"
    echo "|---|---|---|"
    shift 2
    while [ $# -gt 0 ]; do
        t=$(render "$2" "$3" "$4" "$5" img.exr)
        echo "| $1 | $t | $(rms img.exr ref.exr) |"
        shift 5
    done
    echo "| reference | $tref | 0 |"
    echo
}
table "light samples" "256 16 512 16" 1 1 16 512 16  4 4 16 512 16  16 16 16 512 16  64 64 16 512 16
table "maps per light" "16 64 512 16" 1 16 1 512 16  4 16 4 512 16  16 16 16 512 16
table "map size" "16 16 1024 16" 128 16 16 128 16  256 16 16 256 16  512 16 16 512 16
table "gloss samples" "16 16 512 144" 1 16 16 512 1  4 16 16 512 4  16 16 16 512 16  64 16 16 512 64
