#!/usr/bin/env bash
# Renders one RIB of the shared corpus in a scratch copy of its folder tree, as a user would
# (from the file's own folder), and checks exit 0 and that every file Display was written.
set -euo pipefail
penumbra="$1" corpus="$2" rib="$3"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cp -r "$corpus/." "$scratch/"
chmod -R u+w "$scratch"
cd "$scratch/$(dirname "$rib")"
"$penumbra" --quiet "$(basename "$rib")"
status=0
# Display "name" "type": every type but framebuffer writes a file (a leading + adds a display).
while read -r name; do
    [ -f "$name" ] || { echo "missing display output: $name"; status=1; }
done < <(grep -o 'Display *"[^"]*" *"[a-z]*"' "$(basename "$rib")" | grep -v '"framebuffer"' |
         sed -E 's/Display *"\+?([^"]*)".*/\1/' | sort -u)
exit $status
