#!/usr/bin/env bash
# The GPU benchmark for the day a GPU machine is lent: `bash benchmarks/gpu.sh [ATELIER]`
# Builds the release binary (or uses ATELIER, e.g. a binary built elsewhere when the machine
# has no crate registry), runs `atelier bench` on the three style graphs at 1080p and 4K and
# prints one table. Note the figures in docs/performance.md with the card's name.
set -euo pipefail
cd "$(dirname "$0")/.."
atelier=${1:-}
if [[ -z "$atelier" ]]; then
    cargo build --release --quiet
    atelier=./target/release/atelier
fi
frames=${FRAMES:-50}
echo "| graph | size | adapter | frame median (ms) | fps | trivial pass (ms) | frame / trivial |"
echo "|---|---|---|---:|---:|---:|---:|"
for graph in watercolor oil charcoal; do
    for size in 1920x1080 3840x2160; do
        out=$("$atelier" bench "graphs/$graph.ron" --size "$size" --frames "$frames" --warmup 5)
        adapter=$(sed -n '1s/.* on \(.*\): .*/\1/p' <<<"$out")
        frame=$(awk -F'|' '/^\| frame \(/ {gsub(/ ms| /,"",$3); print $3}' <<<"$out")
        trivial=$(awk -F'|' '/^\| one trivial/ {gsub(/ ms| /,"",$3); print $3}' <<<"$out")
        awk -v g="$graph" -v s="$size" -v a="$adapter" -v f="$frame" -v t="$trivial" \
            'BEGIN { printf "| %s | %s | %s | %.3f | %.0f | %.3f | %.1f |\n", g, s, a, f, 1000 / f, t, f / t }'
    done
done
