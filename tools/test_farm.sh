#!/usr/bin/env bash
# The farm tests (ctest entries "cli:farm: ..."): tools/farm against a real one-node Slurm cluster
# started on this machine by tools/slurm-local.
#   tools/test_farm.sh PENUMBRA SOURCE_DIR CASE
# CASE: identical   a 6-frame shot through `tools/farm submit --wait` equals a local render
#       resubmit    a task killed mid-frame; submitting again completes the shot
#       failure     a frame that fails is tried twice, then reported with its FILE:LINE error
#       noslurm     without a reachable Slurm: a clear message, exit 1 (no cluster needed)
# Exit 77 (skipped, with the reason) when the cluster cannot run here.
set -euo pipefail
penumbra=$(realpath "$1") src=$(realpath "$2") case=$3
farm="$src/tools/farm"
local_slurm="$src/tools/slurm-local"
work=$(mktemp -d)
fail() { echo "FAIL: $*"; exit 1; }

if [ "$case" = noslurm ]; then
    cd "$work"
    cp "$src/scenes/sequence/orbit.rib" .
    set +e
    out=$(SLURM_CONF="$work/none.conf" "$farm" submit orbit.rib --frames 1-2 2>&1)
    status=$?
    set -e
    echo "$out"
    [ $status -eq 1 ] || fail "exit $status, not 1"
    grep -q "no Slurm" <<< "$out" || fail "the message does not say Slurm is missing"
    set +e
    out=$("$farm" submit orbit.rib --frames 3-1 2>&1)
    status=$?
    set -e
    [ $status -eq 2 ] && grep -q "runs backwards" <<< "$out" || fail "a bad --frames: $out"
    rm -rf "$work"
    echo "ok"
    exit 0
fi

if [ "$(id -u)" != 0 ] || ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
    echo "skipped: the farm tests need root and the Debian packages slurm-wlm munge"
    exit 77
fi
export SLURM_CONF="$work/cluster/slurm.conf"
cleanup() {
    "$local_slurm" stop "$work/cluster" > /dev/null 2>&1 || true
    rm -rf "$work"
}
trap cleanup EXIT
"$local_slurm" start "$work/cluster"

# A local render of the same frames, to compare with: the images must be identical.
same_images() {  # DIR_A DIR_B FRAMES...
    local a=$1 b=$2
    shift 2
    for f in "$@"; do
        local name
        name=$(printf 'orbit.%04d.exr' "$f")
        [ -f "$b/$name" ] || fail "$b/$name is missing"
        idiff -fail 0 -warn 0 "$a/$name" "$b/$name" > /dev/null || fail "$name differs"
    done
}

mkdir -p "$work/local" "$work/shot"
case "$case" in
identical)
    cp "$src/scenes/sequence/orbit.rib" "$work/local/" && cp "$work/local/orbit.rib" "$work/shot/"
    (cd "$work/local" && "$penumbra" --quiet --threads 1 --frames 1-6 orbit.rib)
    cd "$work/shot"
    "$farm" submit orbit.rib --frames 1-6 --chunk 2 --cpus 2 --penumbra "$penumbra" --wait
    same_images "$work/local" "$work/shot" 1 2 3 4 5 6
    python3 - "$work/shot/farm.orbit/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["done"] == 6 and s["tasks"] == 3 and not s["failed"] and not s["missing"], s
assert len(s["previews"]) == 3, s  # the MP4, the GIF and the contact sheet
EOF
    # Captured first: grep -q would stop reading at its match while status still writes.
    out=$("$farm" status --dir farm.orbit)
    grep -q "6 of 6 frames done" <<< "$out" || fail "status: $out"
    ;;
resubmit)
    # Slower frames, so that a task can be killed in the middle of one.
    sed 's/^PixelSamples 3 3/PixelSamples 10 10/' "$src/scenes/sequence/orbit.rib" > "$work/local/orbit.rib"
    cp "$work/local/orbit.rib" "$work/shot/"
    cd "$work/shot"
    "$farm" submit orbit.rib --frames 1-6 --chunk 3 --cpus 1 --penumbra "$penumbra"
    array=$(python3 -c "import json; print(json.load(open('farm.orbit/shot.json'))['array_job'])")
    # Kill task 0 once its first frame is written: it is inside its second.
    for _ in $(seq 1 600); do [ -f orbit.0001.exr ] && break; sleep 0.1; done
    [ -f orbit.0001.exr ] || fail "frame 1 never appeared"
    scancel "${array}_0"
    for _ in $(seq 1 600); do [ -f farm.orbit/summary.json ] && break; sleep 0.2; done
    [ -f farm.orbit/summary.json ] || fail "no summary after the kill"
    set +e
    "$farm" status --dir farm.orbit
    status=$?
    set -e
    [ $status -eq 1 ] || fail "status after the kill exits $status, not 1"
    ls orbit.*.exr.penumbra-tmp 2> /dev/null && fail "a partial image was left"
    [ -f orbit.0003.exr ] && fail "frame 3 exists though its task was killed"
    touch -d "2000-01-01" orbit.0001.exr
    "$farm" submit orbit.rib --frames 1-6 --chunk 3 --cpus 1 --penumbra "$penumbra" --wait
    [ "$(stat -c %Y orbit.0001.exr)" = "$(date -d 2000-01-01 +%s)" ] \
        || fail "frame 1 was rendered again"
    (cd "$work/local" && "$penumbra" --quiet --frames 1-6 orbit.rib)
    same_images "$work/local" "$work/shot" 1 2 3 4 5 6
    ;;
failure)
    # Frame 3 reads an archive that is not there.
    sed '/^FrameBegin 3$/,/^FrameEnd$/ s/^WorldBegin$/WorldBegin\nReadArchive "missing.rib"/' \
        "$src/scenes/sequence/orbit.rib" > "$work/shot/orbit.rib"
    cd "$work/shot"
    set +e
    out=$("$farm" submit orbit.rib --frames 1-4 --chunk 2 --cpus 1 --penumbra "$penumbra" --wait)
    status=$?
    set -e
    echo "$out"
    [ $status -eq 1 ] || fail "--wait exits $status for a failed frame, not 1"
    grep -q 'frame 3 failed: .*orbit.rib:[0-9]*: error: .*missing.rib' <<< "$out" \
        || fail "the failed frame is not reported with its error"
    grep -q "failed 2" farm.orbit/tasks/1.state || fail "the failing task ran $(cat farm.orbit/tasks/1.state)"
    [ -f farm.orbit/tasks/1.err.1 ] || fail "no first attempt"
    grep -q 'frame 4 failed: not rendered: its task stopped at frame 3' <<< "$out" \
        || fail "frame 4 is not reported as never begun"
    for f in 1 2; do [ -f "$(printf 'orbit.%04d.exr' $f)" ] || fail "frame $f missing"; done
    ;;
*)
    echo "unknown case $case"
    exit 2
    ;;
esac
echo "ok"
