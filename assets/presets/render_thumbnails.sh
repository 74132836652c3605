#!/usr/bin/env bash
# Renders every preset's thumbnail: `bash assets/presets/render_thumbnails.sh`
# (tests/it/presets.rs checks that the thumbnails match what the presets render).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
for preset in assets/presets/*.ron; do
    name=$(basename "$preset" .ron)
    ./target/release/atelier render --preset "$name" --size 192x108 -o "assets/presets/$name.png"
done
