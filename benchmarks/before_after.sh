#!/usr/bin/env bash
# Before and after a change, measured the same way: runs `atelier bench` with two binaries
# (built from the two commits) on the same graph and size, one after the other, and prints the
# frame, encode time and every pass side by side.
#   bash benchmarks/before_after.sh OLD_COMMIT OLD_BINARY NEW_COMMIT NEW_BINARY GRAPH SIZE [FRAMES]
# e.g. `git worktree add /tmp/old OLD && (cd /tmp/old && cargo build --release)`, then
#   bash benchmarks/before_after.sh OLD /tmp/old/target/release/atelier \
#       "$(git rev-parse --short HEAD)" target/release/atelier graphs/watercolor.ron 1920x1080
# Both binaries render this checkout's graphs, nodes and shaders (the project folder), so a
# change to WGSL or descriptors needs each commit's own checkout: run it from each in turn.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/provenance.sh
if [[ $# -lt 6 ]]; then
    echo "usage: bash benchmarks/before_after.sh OLD_COMMIT OLD_BINARY NEW_COMMIT NEW_BINARY GRAPH SIZE [FRAMES]" >&2
    exit 2
fi
old_commit=$1 old=$2 new_commit=$3 new=$4 graph=$5 size=$6 frames=${7:-5}
for bin in "$old" "$new"; do
    [[ -x "$bin" ]] || { echo "benchmarks/before_after.sh: $bin is not an executable" >&2; exit 2; }
done
bench() {
    "$1" bench "$graph" --size "$size" --frames "$frames" --warmup 1
}
before=$(bench "$old")
after=$(bench "$new")
# `| name | kind | median | min | max |` rows and the frame and encode rows, by name.
rows() {
    awk -F'|' '
        /^\| frame \(/ { v = $3; gsub(/ ms| /, "", v); print "frame\t" v }
        /^\| encode \+ submit/ { v = $3; gsub(/ ms| /, "", v); print "encode + submit\t" v }
        NF == 7 && $4 ~ /ms/ && $2 !~ /pass/ { n = $2; v = $4; gsub(/^ +| +$/, "", n); gsub(/ ms| /, "", v); print n "\t" v }
    ' <<<"$1"
}
echo "$(provenance "$new") Before: commit \`$old_commit\`; after: commit \`$new_commit\`; same script, same machine, one after the other."
echo
echo "\`atelier bench $graph --size $size --frames $frames\`, medians:"
echo
echo "| measure | before (ms) | after (ms) | after / before |"
echo "|---|---:|---:|---:|"
join -t $'\t' -a 2 -e - -o 0,1.2,2.2 <(rows "$before" | sort -t $'\t' -k1,1) <(rows "$after" | sort -t $'\t' -k1,1) |
    awk -F'\t' '{ r = ($2 + 0 > 0 && $3 + 0 > 0) ? sprintf("%.2f", $3 / $2) : "-"; printf "| %s | %s | %s | %s |\n", $1, $2, $3, r }'
