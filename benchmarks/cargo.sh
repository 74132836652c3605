#!/usr/bin/env bash
# Regenerates the figures of docs/performance.md that come from the cargo benchmarks:
# `bash benchmarks/cargo.sh` runs `cargo bench --bench compile`, `--bench reload` and
# `--bench editor` and writes each one's output, under the line naming the commit, machine and
# adapter (benchmarks/provenance.sh), to docs/bench/compile.md, reload.md and editor.md. Then
# run benchmarks/report.sh (benchmarks/styles.sh does) to fill docs/performance.md.
# About 10 minutes on two CPU cores, most of it building the benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/provenance.sh
cargo build --release --quiet
stamp=$(provenance ./target/release/atelier)
mkdir -p docs/bench
for bench in compile reload editor; do
    # A blank line before the first table row: Markdown starts a table only as a new block.
    output=$(cargo bench --quiet --bench "$bench" | awk '/^\|/ && !t { print ""; t = 1 } { print }')
    {
        echo "$stamp"
        echo
        if [[ $bench == editor ]]; then
            echo '```text'
            echo "$output"
            echo '```'
        else
            echo "$output"
        fi
    } > "docs/bench/$bench.md"
    echo "wrote docs/bench/$bench.md"
done
