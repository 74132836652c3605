#!/usr/bin/env bash
# Regenerates the measured tables of docs/tradeoff.md and docs/performance.md:
# `bash benchmarks/styles.sh` (about 15 minutes on two CPU cores with lavapipe).
# For each style graph at 512x512 and 1920x1080: `atelier bench` (per pass, ratios, memory)
# and `atelier bench --tradeoff` (every tier against reference: table, CSV, plot).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
atelier=./target/release/atelier
out=docs/bench
mkdir -p "$out"
for graph in ${GRAPHS:-watercolor oil oil_kuwahara charcoal}; do
    for size in 512x512 1920x1080; do
        dir="$out/${graph}_$size"
        mkdir -p "$dir"
        frames=10
        [[ $size == 1920x1080 ]] && frames=3
        "$atelier" bench "graphs/$graph.ron" --size "$size" --frames "$frames" > "$dir/bench.md"
        "$atelier" bench "graphs/$graph.ron" --size "$size" --tradeoff --frames "$frames" -o "$dir" > /dev/null
        echo "wrote $dir"
    done
done
bash benchmarks/report.sh
