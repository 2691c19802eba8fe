#!/usr/bin/env bash
# tools/bench end to end, without callgrind (too slow for the suite): two builds on one scene
# with its runs on one thread beside them (--scaling), a history line with the figures, the
# baseline's and the scaling, and the docs tables written from it.
# Usage: tools/test_bench.sh BUILD/penumbra
set -euo pipefail
bin=$(realpath "$1")
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$root/tools/bench" --penumbra "$bin" --baseline "$bin" --threads 2 --repeat 1 --scaling --only torus \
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
c = e["scaling"]
assert c["threads"] == 2 and len(c["walls_1_s"]) == 1 and c["wall_1_s"] == c["walls_1_s"][0], c
assert abs(c["wall_n_s"] - m["walls_s"][0]) < 0.001, (c, m)
assert abs(c["by_medians"] - c["wall_1_s"] / c["wall_n_s"]) < 0.01, c
assert c["by_medians"] == c["by_fastest"] == c["pairwise"] and c["in_process"] > 0, c
PY
printf 'before\n<!-- bench:begin (tools/bench --docs writes this table) -->\nold\n<!-- bench:end -->\nafter\n' \
    > "$work/performance.md"
"$root/tools/bench" --docs-only --history "$work/h.jsonl" --docs-file "$work/performance.md" > /dev/null
grep -q '^| torus | 10,000-face' "$work/performance.md" || { cat "$work/performance.md"; exit 1; }
grep -Eq '^\| torus \| [0-9.]+ s \| [0-9.]+ s \(2\) \| [0-9.]+x \|' "$work/performance.md" ||
    { cat "$work/performance.md"; exit 1; }
! grep -q '^old$' "$work/performance.md"
grep -q '^after$' "$work/performance.md"
echo "tools/bench: ok"
