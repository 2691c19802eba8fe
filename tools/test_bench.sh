#!/usr/bin/env bash
# tools/bench end to end, without callgrind (too slow for the suite): two builds on one scene,
# a history line with the figures and the baseline's, and the README table written from it.
# Usage: tools/test_bench.sh BUILD/penumbra
set -euo pipefail
bin=$(realpath "$1")
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$root/tools/bench" --penumbra "$bin" --baseline "$bin" --threads 2 --repeat 1 --only torus \
    --history "$work/h.jsonl" > "$work/out.txt"
grep -q '^torus ' "$work/out.txt" || { echo "no torus line:"; cat "$work/out.txt"; exit 1; }
python3 - "$work/h.jsonl" <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
assert len(lines) == 1, lines
e = lines[0]
m, b = e["figures"], e["baseline"]["figures"]
assert e["scene"] == "torus" and e["threads"] == 2 and len(e["commit"]) >= 12, e
assert m["micropolygons"] > 100000 and m["micropolygons"] == b["micropolygons"], (m, b)
assert m["sample_tests"] > 0 and m["sample_tests_per_s"] > 0 and m["peak_mb"] > 1, m
assert m["wall_s"] > 0 and len(m["walls_s"]) == 1, m
PY
printf 'before\n<!-- bench:begin (tools/bench --readme writes this table) -->\nold\n<!-- bench:end -->\nafter\n' \
    > "$work/README.md"
"$root/tools/bench" --readme-only --history "$work/h.jsonl" --readme-file "$work/README.md" > /dev/null
grep -q '^| torus | 10,000-face' "$work/README.md" || { cat "$work/README.md"; exit 1; }
! grep -q '^old$' "$work/README.md"
grep -q '^after$' "$work/README.md"
echo "tools/bench: ok"
