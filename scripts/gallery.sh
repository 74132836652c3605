#!/usr/bin/env bash
# The style gallery: renders every style graph on every shipped scene (and a third-party glTF
# sample), measures each picture with `atelier look`, and writes docs/gallery.md with the
# pictures in docs/images/gallery/.
#
#   cargo build --release --bin atelier && bash scripts/gallery.sh
#
# Builds nothing itself: ATELIER names the binary (default target/release/atelier), SIZE the
# render size (default 480x270, the size the look thresholds are set at). A picture that fails
# to render is reported in the gallery and makes the script exit 1 after writing it.
set -euo pipefail

cd "$(dirname "$0")/.."
ATELIER=${ATELIER:-target/release/atelier}
SIZE=${SIZE:-480x270}
IMAGES=docs/images/gallery
PAGE=docs/gallery.md

if [[ ! -x $ATELIER ]]; then
    echo "gallery: $ATELIER is not an executable: run \`cargo build --release --bin atelier\` or set ATELIER" >&2
    exit 2
fi

styles=(watercolor oil oil_kuwahara charcoal)
# Scene file and the title it has in the gallery; the teapot appears once its generator
# ships it.
scenes=(
    "assets/scenes/sphere_study.gltf|Sphere study"
    "assets/scenes/teapot.gltf|Utah teapot"
    "assets/scenes/still_life.gltf|Still life"
    "tests/data/gltf/BoxTextured.gltf|BoxTextured (Khronos glTF sample model, CC BY 4.0, Cesium; third-party)"
)

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$IMAGES"

# The graph's paper colour as 8-bit sRGB, the way a render encodes it: the default of its
# exposed `substrate_color` (linear), white when the graph has none.
paper_of() {
    local linear
    linear=$(sed -n 's/.*"substrate_color":.*default: \[\([^]]*\)\].*/\1/p' "graphs/$1.ron" | head -n 1)
    [[ -n $linear ]] || linear="1.0, 1.0, 1.0"
    awk -v c="$linear" 'BEGIN {
        n = split(c, v, /, */)
        for (i = 1; i <= n; i++) {
            x = v[i] + 0; if (x < 0) x = 0; if (x > 1) x = 1
            s = (x <= 0.0031308) ? 12.92 * x : 1.055 * x ^ (1 / 2.4) - 0.055
            printf "%s%d", (i > 1 ? "," : ""), int(s * 255 + 0.5)
        }
    }'
}

# `value >= limit` (or <=) on decimals, for the ✓/✗ marks.
meets() { awk -v a="$1" -v op="$2" -v b="$3" 'BEGIN { exit !((op == ">=") ? (a >= b) : (a <= b)) }'; }
mark() { if meets "$@"; then echo "✓"; else echo "✗"; fi; }
percent() { awk -v v="$1" 'BEGIN { printf "%.1f %%", 100 * v }'; }

adapter=""
failures=0
body="$tmp/body.md"
: >"$body"

for entry in "${scenes[@]}"; do
    scene=${entry%%|*}
    title=${entry#*|}
    if [[ ! -f $scene ]]; then
        echo "gallery: $scene does not exist yet; left out" >&2
        continue
    fi
    stem=$(basename "$scene" .gltf)
    {
        echo "## $title"
        echo
        echo "\`$scene\`"
        echo
        printf '|'; for s in "${styles[@]}"; do printf ' %s |' "$s"; done; echo
        printf '|'; for _ in "${styles[@]}"; do printf '%s' '---|'; done; echo
    } >>"$body"
    pictures="|"
    measures="|"
    for style in "${styles[@]}"; do
        png="$IMAGES/${stem}_${style}.png"
        depth="$tmp/${stem}_${style}_depth.exr"
        log="$tmp/render.log"
        echo "gallery: $style on $scene" >&2
        if ! "$ATELIER" render "graphs/$style.ron" --scene "$scene" --size "$SIZE" -o "$png" 2>"$log" ||
            ! "$ATELIER" render "graphs/$style.ron" --scene "$scene" --size "$SIZE" \
                --target scene.depth -o "$depth" 2>>"$log"; then
            cat "$log" >&2
            why=$(grep -m 1 '^error' "$log" | sed 's/|/\\|/g' || true)
            pictures+=" (render failed) |"
            measures+=" ${why:-render failed} |"
            failures=$((failures + 1))
            continue
        fi
        line=$(grep -m 1 '^rendered' "$log" || true)
        if [[ -z $adapter ]]; then
            adapter=$(sed -n 's/.*\] on \(.*\) in [0-9.]* ms:.*/\1/p' <<<"$line")
        fi
        ms=$(sed -n 's/.* in \([0-9.]*\) ms:.*/\1/p' <<<"$line")
        args=(look "$png" --depth "$depth" --paper "$(paper_of "$style")")
        # oil_kuwahara is measured against oil, the graph it must visibly differ from.
        if [[ $style == oil_kuwahara && -f $IMAGES/${stem}_oil.png ]]; then
            args+=(--against "$IMAGES/${stem}_oil.png")
        fi
        if ! look=$("$ATELIER" "${args[@]}" 2>"$log"); then
            cat "$log" >&2
            pictures+=" ![$style on $title](images/gallery/${stem}_${style}.png) |"
            measures+=" look failed: $(head -n 1 "$log" | sed 's/|/\\|/g') |"
            failures=$((failures + 1))
            continue
        fi
        declare -A m=()
        for kv in $look; do m[${kv%%=*}]=${kv#*=}; done
        cell="coherency ${m[coherency]}"
        [[ $style == oil ]] && cell+=" $(mark "${m[coherency]}" '>=' 0.45)"
        cell+="<br>object luma p5 ${m[obj_luma_p5]}"
        [[ $style == charcoal ]] && cell+=" $(mark "${m[obj_luma_p5]}" '<=' 0.15)"
        cell+=", p50 ${m[obj_luma_p50]}"
        cell+="<br>below 0.5: $(percent "${m[obj_dark_frac]}")"
        [[ $style == charcoal ]] && cell+=" $(mark "${m[obj_dark_frac]}" '>=' 0.35)"
        cell+="<br>object min luma ${m[obj_luma_min]}"
        [[ $style == watercolor ]] && cell+=" $(mark "${m[obj_luma_min]}" '>=' 0.12)"
        cell+=", image p1 ${m[img_luma_p1]}"
        cell+="<br>chroma ${m[chroma]}"
        [[ $style == charcoal ]] && cell+=" $(mark "${m[chroma]}" '<=' 0)"
        cell+="<br>on paper colour: $(percent "${m[paper_frac]}")"
        cell+="<br>objects: $(percent "${m[object_frac]}") of the image"
        if [[ -n ${m[mean_object_diff]:-} ]]; then
            diff255=$(awk -v d="${m[mean_object_diff]}" 'BEGIN { printf "%.2f", 255 * d }')
            cell+="<br>differs from oil: ${diff255}/255 $(mark "${m[mean_object_diff]}" '>=' 0.015686)"
        fi
        cell+="<br>render ${ms} ms"
        unset m
        pictures+=" ![$style on $title](images/gallery/${stem}_${style}.png) |"
        measures+=" $cell |"
    done
    {
        echo "$pictures"
        echo "$measures"
        echo
    } >>"$body"
done

commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if [[ -n $(git status --porcelain -- shaders nodes graphs assets src 2>/dev/null) ]]; then
    commit+=" with uncommitted changes to shaders, nodes, graphs, assets or src"
fi

{
    cat <<EOF
# Gallery

Every style graph on every shipped scene and a third-party glTF sample model, rendered by
\`atelier\` at ${SIZE} and measured with \`atelier look\`. The measures and their thresholds
are defined in [look-measures.md](look-measures.md); ✓/✗ marks the threshold a style must
meet. They are proxies: the pictures are what counts.

Made by \`bash scripts/gallery.sh\` (generated file: do not edit) on **${adapter:-an unknown adapter}**
at commit **${commit}**, $(date -u +%Y-%m-%d). Each picture is

\`\`\`sh
atelier render graphs/STYLE.ron --scene SCENE --size ${SIZE} -o docs/images/gallery/SCENE_STYLE.png
atelier render graphs/STYLE.ron --scene SCENE --size ${SIZE} --target scene.depth -o depth.exr
atelier look docs/images/gallery/SCENE_STYLE.png --depth depth.exr --paper R,G,B [--against SCENE_oil.png]
\`\`\`

with the paper colour of the graph's \`substrate_color\` (sRGB) and, for \`oil_kuwahara\`, the
\`oil\` picture of the same scene to differ from.

EOF
    cat "$body"
} >"$tmp/gallery.md"
mv "$tmp/gallery.md" "$PAGE"
echo "gallery: wrote $PAGE ($failures failure(s))" >&2
[[ $failures -eq 0 ]]
