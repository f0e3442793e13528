#!/usr/bin/env bash
# Whole-run figures for the streaming pipeline, on this machine's
# adapter: peak memory (maximum resident set size, /usr/bin/time -v) of a
# 600-frame and a 20,000-frame spin run at 1280x720 to PNG, and end-to-end
# frames per second of spin at 1280x720 to PNG, GIF and MP4 (median of 3).
#
#   bash benches/whole-run.sh [OUT_DIR]      # default /tmp/quadframe-bench
#
# The 20,000-frame run writes about 6 GB of PNGs into OUT_DIR and removes
# them afterwards; it takes a few minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/quadframe
out=${1:-/tmp/quadframe-bench}
mkdir -p "$out"

peak() { # frames
    local seconds
    seconds=$(python3 -c "print(($1 - 1) / 60)")
    /usr/bin/time -v "$bin" --quiet --scenario spin --duration "$seconds" \
        --size 1280x720 --frames "$out/mem" 2> "$out/time.log"
    local kb
    kb=$(awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}' "$out/time.log")
    local wall
    wall=$(awk '/Elapsed \(wall clock\)/ {print $NF}' "$out/time.log")
    echo "peak memory, $1 frames: $((kb / 1024)) MB (wall $wall)"
    rm -rf "$out/mem"
}

fps() { # label, output flags...
    local label=$1
    shift
    local runs=()
    for _ in 1 2 3; do
        local line
        line=$("$bin" --scenario spin --size 1280x720 "$@" 2>&1 | grep -o '([0-9.]* frames/s)' | tr -d '(' )
        runs+=("${line%% *}")
        rm -rf "$out/fps" "$out"/spin.*
    done
    local median
    median=$(printf '%s\n' "${runs[@]}" | sort -g | sed -n 2p)
    echo "spin 1280x720 to $label: median $median frames/s (runs: ${runs[*]})"
}

echo "adapter: $("$bin" --scenario hover --duration 0.01 --size 64x64 --frames "$out/probe" 2>&1 | grep '^adapter:' || true)"
rm -rf "$out/probe"
fps PNG --frames "$out/fps"
fps GIF --video "$out/spin.gif"
if command -v ffmpeg >/dev/null; then fps MP4 --video "$out/spin.mp4"; fi
peak 600
peak 20000
