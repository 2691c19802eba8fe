#!/usr/bin/env bash
# What each REYES approximation costs and saves: renders a scene (default: figures 7 and 8) at
# its own samples with the REYES hider as it is (shadow maps, reflection maps, shading at
# shutter open), then with each approximation swapped for rays in turn (Attribute "light"
# "shadows" ["raytrace"], Attribute "reflection" "map" ["raytrace"], then the ray tracer itself),
# against a ray-traced reference at 16 times the samples. Prints a Markdown table of time and
# error (rmse, FLIP) per variant. With --docs (and the default scenes) the tables also replace
# those between the approximations markers of docs/raytrace.md.
#   tools/approximations.sh [--docs] [PENUMBRA] [SCENE.rib ...]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
docs=""
if [ "${1:-}" = --docs ]; then
    docs="$root/docs/raytrace.md"
    shift
fi
pen="${1:-$root/build/penumbra}"
shift || true
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=("$root/scenes/paper/fig7_paper_clip.rib" "$root/scenes/paper/fig8_billiard_balls.rib")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$root/scenes/." "$work/"
tables="$work/tables.md"
seconds() {
    local t0 t1
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s.%N)
    printf '%.2f' "$(echo "$t1 - $t0" | bc)"
}
metric() { python3 -c "import json,sys; print('%.5f' % json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
for scene in "${scenes[@]}"; do (
    name=$(basename "$scene" .rib)
    dir="$work/$(basename "$(dirname "$scene")")"
    [ -d "$dir" ] || { dir="$work/x"; mkdir -p "$dir"; cp "$scene" "$dir/"; }
    cd "$dir"
    rib="$name.rib"
    sed -E 's/"shadows" \["on"\]/"shadows" ["raytrace"]/g' "$rib" > rays_shadows.rib
    sed -E 's/Attribute "reflection" "map" \["[^"]*"\]/Attribute "reflection" "map" ["raytrace"]/g' \
        rays_shadows.rib > rays_both.rib
    # The reference: the ray tracer at 4x4 times the pixel samples.
    awk '/^PixelSamples/ {print "PixelSamples", $2 * 4, $3 * 4; next} {print}' "$rib" > reference.rib
    tref=$(seconds "$pen" --quiet --hider raytrace reference.rib -o reference.exr)
    echo "### $name (reference: ray traced, 16x the samples, ${tref}s)"
    echo
    echo "| variant | time (s) | rmse | FLIP |"
    echo "|---|---|---|---|"
    for v in "reyes:$rib:hidden:REYES (shadow maps, reflection maps, shading at shutter open)" \
             "shadows:rays_shadows.rib:hidden:REYES, shadows by rays" \
             "both:rays_both.rib:hidden:REYES, shadows and reflections by rays" \
             "raytrace:$rib:raytrace:ray tracer (each sample shaded at its own time)"; do
        IFS=: read -r key file hider label <<< "$v"
        t=$(seconds "$pen" --quiet --hider "$hider" "$file" -o "$key.exr")
        "$pen" compare "$key.exr" reference.exr --json > "$key.json"
        echo "| $label | $t | $(metric "$key.json" rmse) | $(metric "$key.json" flip) |"
    done
    echo
    cd "$work"
) | tee -a "$tables"; done
if [ -n "$docs" ]; then
    python3 - "$docs" "$tables" << 'PY'
import sys
page, tables = sys.argv[1], open(sys.argv[2]).read().strip()
begin, end = "<!-- approximations:begin (tools/approximations.sh --docs) -->", "<!-- approximations:end -->"
text = open(page).read()
if begin not in text or end not in text:
    sys.exit(f"approximations: {page} has no markers")
head, rest = text.split(begin, 1)
open(page, "w").write(head + begin + "\n\n" + tables + "\n\n" + end + rest.split(end, 1)[1])
PY
fi
