#!/usr/bin/env bash
# Regenerates the measured tables of docs/tradeoff.md and docs/performance.md:
# `bash benchmarks/styles.sh` (about 25 minutes on two CPU cores with lavapipe).
# For each style graph at 512x512 and 1920x1080: `atelier bench` (per pass, ratios, memory,
# encode time, throughput), `atelier bench --tradeoff` (every tier against reference: table,
# CSV, plot) and `atelier bench --edit` (the latency of a slider on the last node, and for
# watercolor on one in the middle). Every file written starts with the commit, machine and
# adapter it was measured on (benchmarks/provenance.sh); run it on a committed tree.
# Then benchmarks/report.sh assembles docs/tradeoff.md and fills the generated blocks of
# docs/performance.md.
# ATELIER=path uses that binary instead of building the release one. `SMOKE=1` (CI): one
# graph at 32x32, one frame, everything written to a temporary folder (nothing under docs/).
# GRAPHS="oil charcoal", SIZES=512x512 and ONLY="bench tradeoff edit" (any of the three)
# remeasure part of it; each file written names its own commit.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/provenance.sh
atelier=${ATELIER:-}
if [[ -z "$atelier" ]]; then
    cargo build --release --quiet
    atelier=./target/release/atelier
fi
if [[ "${SMOKE:-0}" == 1 ]]; then
    out=$(mktemp -d)
    trap 'rm -rf "$out"' EXIT
    graphs=${GRAPHS:-watercolor} sizes="32x32"
else
    out=docs/bench
    graphs=${GRAPHS:-watercolor oil oil_kuwahara charcoal} sizes=${SIZES:-512x512 1920x1080}
fi
mkdir -p "$out"
only=${ONLY:-bench tradeoff edit}
stamp=$(provenance "$atelier")
for graph in $graphs; do
    for size in $sizes; do
        dir="$out/${graph}_$size"
        mkdir -p "$dir"
        frames=10
        [[ $size == 1920x1080 ]] && frames=3
        [[ "${SMOKE:-0}" == 1 ]] && frames=1
        if [[ " $only " == *" bench "* ]]; then
            { echo "$stamp"; echo; "$atelier" bench "graphs/$graph.ron" --size "$size" --frames "$frames"; } > "$dir/bench.md"
        fi
        if [[ " $only " == *" tradeoff "* ]]; then
            "$atelier" bench "graphs/$graph.ron" --size "$size" --tradeoff --frames "$frames" -o "$dir" > /dev/null
            { echo "$stamp"; echo; cat "$dir/tradeoff.md"; } > "$dir/tradeoff.md.new"
            mv "$dir/tradeoff.md.new" "$dir/tradeoff.md"
        fi
        if [[ " $only " == *" edit "* ]]; then
            edits="lighting.shading"
            [[ $graph == watercolor ]] && edits="lighting.shading darken.intensity"
            {
                echo "$stamp"
                for edit in $edits; do
                    echo
                    "$atelier" bench "graphs/$graph.ron" --size "$size" --frames "$((frames * 2))" --warmup 1 --edit "$edit"
                done
            } > "$dir/edit.md"
        fi
        echo "wrote $dir"
    done
done
if [[ "${SMOKE:-0}" == 1 ]]; then
    BENCH_DIR="$out" bash benchmarks/report.sh
    # The report must have found the measurements: a renamed file or column shows here.
    for graph in $graphs; do
        grep -q "^## $graph at " "$out/tradeoff.md" || { echo "no $graph in the report" >&2; exit 1; }
        grep -q "^| $graph | " "$out/summary.md" || { echo "no $graph in the summary" >&2; exit 1; }
        grep -q "^| $graph | .* | lighting.shading | " "$out/edits.md" || { echo "no $graph in the edit table" >&2; exit 1; }
    done
    grep -q "^Measured at commit " "$out/summary.md" || { echo "the summary names no commit" >&2; exit 1; }
    echo "smoke ok"
else
    bash benchmarks/report.sh
fi
