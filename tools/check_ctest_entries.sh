#!/usr/bin/env bash
# Every ctest entry of the Catch2 binary must name one of its test cases: a name that
# catch_discover_tests splits (at ';') becomes entries that match nothing and pass without
# running. Fails, naming them, when any does.
set -euo pipefail
tests="$1" build="$2"
# (Catch2 exits with the number of test cases it listed.)
names=$({ "$tests" --list-test-names-only || true; } | sed 's/^ *//' | sort -u)
orphans=$(ctest --test-dir "$build" -N | sed -n 's/^ *Test *#[0-9]*: //p' | while read -r t; do
    case "$t" in corpus:* | paper:* | cli:*) continue ;; esac
    printf '%s\n' "$names" | grep -xF -- "$t" > /dev/null || echo "$t"
done)
if [ -n "$orphans" ]; then
    echo "ctest entries that match no test case:"
    printf '  %s\n' "$orphans"
    exit 1
fi
echo "every ctest entry names a test case ($(printf '%s\n' "$names" | wc -l) test cases)"
