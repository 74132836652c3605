#!/usr/bin/env bash
# Sourced by the benchmark scripts: `provenance ATELIER` prints the line every generated
# measurement file starts with — the commit measured (and whether the tree had uncommitted
# changes), the machine (CPU model, cores, OS), the adapter the binary renders on, the date.
# Prose in docs/ cites a figure only from a file that carries this line.

provenance() {
    local atelier=$1 commit dirty cpu adapter
    commit=$(git rev-parse --short=10 HEAD 2>/dev/null || echo unknown)
    dirty=""
    if [[ -n "$(git status --porcelain --untracked-files=no -- src shaders nodes graphs assets Cargo.toml Cargo.lock 2>/dev/null)" ]]; then
        dirty=" with uncommitted changes to the code"
    fi
    cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -1)
    [[ -n "$cpu" ]] || cpu=$(uname -m)
    adapter=$("$atelier" bench graphs/soft_glow.ron --size 8x8 --frames 1 --warmup 0 --json \
        | sed -n 's/.*"adapter":"\([^"]*\)".*/\1/p')
    [[ -n "$adapter" ]] || { echo "provenance: cannot read the adapter from $atelier" >&2; return 1; }
    echo "Measured at commit \`$commit\`$dirty on $cpu ($(nproc) cores, $(uname -sr)), adapter $adapter, $(date -u +%F)."
}
