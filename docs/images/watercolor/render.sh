#!/usr/bin/env bash
# Renders the pictures of docs/watercolor.md: `bash docs/images/watercolor/render.sh`
# Each picture is the named socket of graphs/watercolor.ron on the default still life.
set -euo pipefail
cd "$(dirname "$0")/../../.."
cargo build --release --quiet
atelier=./target/release/atelier
out=docs/images/watercolor
size=480x270
for target in paper.substrate prep.color edges.edges density.color filters.edges bleed.color \
    darken.color gaps.color application.color distortion.color aa.color lighting.color; do
    "$atelier" render graphs/watercolor.ron --size "$size" --target "$target" -o "$out/${target/./_}.png"
done
"$atelier" render graphs/watercolor.ron --size 640x360 -o "$out/watercolor.png"
"$atelier" render graphs/watercolor.ron --scene assets/scenes/sphere_study.gltf --size 360x360 \
    -o "$out/sphere_study.png"
