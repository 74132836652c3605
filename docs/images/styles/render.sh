#!/usr/bin/env bash
# Renders the pictures of docs/control-scheme.md: `bash docs/images/styles/render.sh`
# One scene file (the still life, with its painted controls) through the three style graphs.
set -euo pipefail
cd "$(dirname "$0")/../../.."
cargo build --release --quiet
for style in watercolor oil charcoal; do
    ./target/release/atelier render "graphs/$style.ron" --size 480x270 -o "docs/images/styles/$style.png"
    ./target/release/atelier render "graphs/$style.ron" --scene assets/scenes/sphere_study.gltf \
        --size 240x240 -o "docs/images/styles/${style}_sphere.png"
done
./target/release/atelier render graphs/oil_kuwahara.ron --size 480x270 -o docs/images/styles/oil_kuwahara.png
