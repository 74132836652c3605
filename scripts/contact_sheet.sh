#!/usr/bin/env bash
# A short sequence per style: renders the animated still life (frames 0..48 at 24 fps, the
# bouncing sphere, the turning box and the camera dolly) in each style and joins every 8th
# frame into one contact sheet, a row per style: docs/images/animation/contact_sheet.png.
#
#   cargo build --release --bin atelier --example contact_sheet && bash scripts/contact_sheet.sh
#
# ATELIER names the binary (default target/release/atelier), SHEET the example (default
# target/release/examples/contact_sheet), SIZE the frame size (default 256x144).
set -euo pipefail

cd "$(dirname "$0")/.."
ATELIER=${ATELIER:-target/release/atelier}
SHEET=${SHEET:-target/release/examples/contact_sheet}
SIZE=${SIZE:-256x144}
OUT=${OUT:-docs/images/animation/contact_sheet.png}
styles=(watercolor oil charcoal)
frames=(0 8 16 24 32 40 48)

for tool in "$ATELIER" "$SHEET"; do
    if [[ ! -x $tool ]]; then
        echo "contact_sheet: $tool is not an executable: run \`cargo build --release --bin atelier --example contact_sheet\` or set ATELIER / SHEET" >&2
        exit 2
    fi
done

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
picked=()
for style in "${styles[@]}"; do
    "$ATELIER" render "graphs/$style.ron" --scene assets/scenes/still_life_animated.gltf \
        --size "$SIZE" --frames "0..${frames[-1]}" --fps 24 -o "$tmp/${style}_##.png"
    for f in "${frames[@]}"; do
        picked+=("$(printf '%s/%s_%02d.png' "$tmp" "$style" "$f")")
    done
done
mkdir -p "$(dirname "$OUT")"
"$SHEET" "$OUT" "${#frames[@]}" "${picked[@]}"
