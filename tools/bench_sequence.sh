#!/usr/bin/env bash
# Sequence benchmarks (issue 10; figures in docs/sequences-and-farm.md), not timed tests:
#   tools/bench_sequence.sh PENUMBRA [OLD_PENUMBRA] [memory|throughput|farm]...
# memory:     peak resident memory for 20, 400 and 4,000 frames of the same content
#             (tools/make_sequence_bench.py, 1,000 moving spheres a frame, on standard input)
# throughput: seconds per frame of a 100-frame shot on 1 and 2 threads, streaming and not
#             (--validate-first parses everything first, as before streaming)
# farm:       wall time of a 24-frame shot on the local Slurm (../shared/farm) at --chunk 1, 4, 24
# OLD_PENUMBRA, when given, is measured beside it in the same run (the machine is shared).
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
new=$(realpath "$1")
old=""
shift
if [ $# -gt 0 ] && [ -x "$1" ]; then old=$(realpath "$1"); shift; fi
parts=("$@")
[ ${#parts[@]} -gt 0 ] || parts=(memory throughput farm)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
gen="$src/tools/make_sequence_bench.py"
measure() {  # LABEL CMD...: "LABEL: S s, M MiB"
    local label=$1
    shift
    /usr/bin/time -f "%e %M" -o "$work/t" "$@" > /dev/null 2> "$work/err" || { cat "$work/err"; exit 1; }
    read -r s kb < "$work/t"
    printf '%-44s %8.2f s %8.1f MiB\n' "$label" "$s" "$(echo "$kb / 1024" | bc -l)"
    rm -f bench.*.exr
}
for part in "${parts[@]}"; do
    case "$part" in
    memory)
        # (The 4,000-frame shot is 690 MB of RIB: it goes through a pipe. The previous commit
        # held every frame before the first rendered, so it is measured at 20 and 400 only.)
        for n in 20 400 4000; do
            measure "memory: $n frames, streaming" bash -c \
                "python3 '$gen' $n | '$new' --quiet --threads 2 -"
            if [ -n "$old" ] && [ "$n" != 4000 ]; then
                measure "memory: $n frames, previous commit" bash -c \
                    "python3 '$gen' $n | '$old' --quiet --threads 2 -"
            fi
        done
        ;;
    throughput)
        python3 "$gen" 100 > s100.rib
        for t in 1 2; do
            measure "100 frames, $t thread(s), streaming" "$new" --quiet --threads $t s100.rib
            measure "100 frames, $t thread(s), --validate-first" "$new" --quiet --threads $t \
                --validate-first s100.rib
            [ -z "$old" ] || measure "100 frames, $t thread(s), previous commit" "$old" --quiet \
                --threads $t s100.rib
        done
        ;;
    farm)
        export FARM_DIR="$work/cluster" SLURM_CONF="$work/cluster/run/slurm.conf"
        bash "$src/../shared/farm/start.sh" > /dev/null
        python3 "$gen" 24 200 > shot.rib
        for chunk in 1 4 24; do
            rm -rf farm.shot bench.*.exr
            start=$(date +%s.%N)
            "$src/tools/farm" submit shot.rib --frames 1-24 --chunk $chunk --cpus 1 \
                --penumbra "$new" --no-movie --wait > "$work/farm.out"
            end=$(date +%s.%N)
            printf 'farm: 24 frames, --chunk %-3s %6.1f s wall (%s)\n' "$chunk" \
                "$(echo "$end - $start" | bc -l)" "$(sed -n 2p "$work/farm.out")"
        done
        measure "farm: the same 24 frames locally, 2 threads" "$new" --quiet --threads 2 shot.rib
        bash "$src/../shared/farm/stop.sh" > /dev/null
        ;;
    *) echo "unknown part $part" >&2; exit 2 ;;
    esac
done
