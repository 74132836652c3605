#!/usr/bin/env bash
# The GPU benchmark for the day a GPU machine is lent: `bash benchmarks/gpu.sh [ATELIER]`
# Builds the release binary (or uses ATELIER, e.g. a binary built elsewhere when the machine
# has no crate registry), runs `atelier bench` on the three style graphs at 1080p and 4K and
# prints one table: the adapter, a frame's latency, the throughput with the frames in flight
# (fps), the CPU time to encode and submit a frame and, with BANDWIDTH=GBPS (e.g. 3350 for an
# H100), the plan's bandwidth floor and measured / floor; writes it, under the line naming
# the commit, machine and adapter (benchmarks/provenance.sh), to docs/bench/gpu.md.
# `SMOKE=1` (CI): one frame, no warm-up, at 64x64, to show the script and the output it
# parses still work; it writes nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/provenance.sh
atelier=${1:-}
if [[ -z "$atelier" ]]; then
    cargo build --release --quiet
    atelier=./target/release/atelier
fi
if [[ "${SMOKE:-0}" == 1 ]]; then
    frames=1 warmup=0 sizes="64x64"
else
    frames=${FRAMES:-50} warmup=5 sizes="1920x1080 3840x2160"
fi
bandwidth=()
if [[ -n "${BANDWIDTH:-}" ]]; then
    bandwidth=(--bandwidth "$BANDWIDTH")
fi
table() {
    echo "$(provenance "$atelier")"
    echo
    echo "| graph | size | adapter | latency (ms) | throughput (fps) | encode + submit (ms) | floor (ms) | measured / floor |"
    echo "|---|---|---|---:|---:|---:|---:|---:|"
    for graph in watercolor oil charcoal; do
        for size in $sizes; do
            out=$("$atelier" bench "graphs/$graph.ron" --size "$size" --frames "$frames" --warmup "$warmup" "${bandwidth[@]}")
            adapter=$(sed -n '1s/.* on \(.*\): .*/\1/p' <<<"$out")
            frame=$(awk -F'|' '/^\| frame \(/ {gsub(/ ms| /,"",$3); print $3}' <<<"$out")
            encode=$(awk -F'|' '/^\| encode \+ submit/ {gsub(/ ms| /,"",$3); print $3}' <<<"$out")
            fps=$(sed -n 's/^| throughput: .*(\([0-9.]*\) fps).*/\1/p' <<<"$out")
            floor=$(sed -n 's/^| bandwidth floor: [^|]*| \([0-9.]*\) ms (measured \/ floor = \([0-9.]*\)).*/\1 \2/p' <<<"$out")
            # An empty field means `atelier bench` changed its table: fail rather than print 0.
            if [[ -z "$adapter" || -z "$frame" || -z "$encode" || -z "$fps" || ( ${#bandwidth[@]} -gt 0 && -z "$floor" ) ]]; then
                echo "benchmarks/gpu.sh: cannot parse \`atelier bench\` output for $graph $size:" >&2
                echo "$out" >&2
                exit 1
            fi
            read -r floor_ms ratio <<<"${floor:-- -}"
            echo "| $graph | $size | $adapter | $frame | $fps | $encode | $floor_ms | $ratio |"
        done
    done
}
if [[ "${SMOKE:-0}" == 1 ]]; then
    table
else
    table > docs/bench/gpu.md.new
    mv docs/bench/gpu.md.new docs/bench/gpu.md
    cat docs/bench/gpu.md
fi
