#import atelier::sampling::{load_uv, sample_bilinear}
#import atelier::ryb::mix_ryb
#import atelier::frame::frame

struct Params {
    width: i32,
    gap_mode: u32,
    substrate_color: vec4<f32>,
    rules: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var edges: texture_2d<f32>;
@group(0) @binding(3) var edge_ctrl: texture_2d<f32>;

// Ray steps (MNPR caps them at 10; 20 allows double render scale).
const MAX_STEPS: i32 = 20;

fn edge_b(uv: vec2<f32>, dx: i32, dy: i32) -> f32 {
    return load_uv(edges, uv + vec2<f32>(f32(dx), f32(dy)) * frame.texel).b;
}

// The two sets of thresholds (docs/watercolor.md): the thesis' Algorithm 1 and MNPR's shader.
struct Rules {
    // The pass acts where the extended (widened) edge exceeds this.
    extended_edge: f32,
    // A neighbour belongs to another wash when its colour differs by more than this.
    color_difference: f32,
    // How many steps the walk across the edge may take (the thesis: m; MNPR: m - 1).
    steps: i32,
};

fn rules_for(r: i32) -> Rules {
    if (params.rules == 1u) {
        return Rules(0.1, 0.33, r - 1);
    }
    return Rules(0.2, 0.5, r);
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let e4 = load_uv(edges, uv);
    let e = e4.b;
    let r = clamp(i32(round(f32(params.width) * frame.scale)), 1, MAX_STEPS);
    let rules = rules_for(r);
    // p of Algorithm 1: the art-directed width in pixels, in [-m, m].
    let go = load_uv(edge_ctrl, uv).b * f32(r);
    let threshold = 1.0 / f32(r);
    // Only painted, un-bled pixels on an edge.
    if (c.a <= 0.1 || e4.a >= 0.01 || e <= rules.extended_edge || abs(go) <= 0.1) {
        return c;
    }
    // Direction across the edge: the gradient of the edge band (D3D convention, y down).
    let gx = (edge_b(uv, 1, 0) + 0.5 * (edge_b(uv, 1, -1) + edge_b(uv, 1, 1)))
        - (edge_b(uv, -1, 0) + 0.5 * (edge_b(uv, -1, -1) + edge_b(uv, -1, 1)));
    let gy = (edge_b(uv, 0, 1) + 0.5 * (edge_b(uv, 1, 1) + edge_b(uv, -1, 1)))
        - (edge_b(uv, 0, -1) + 0.5 * (edge_b(uv, 1, -1) + edge_b(uv, -1, -1)));
    let glen = length(vec2<f32>(gx, gy));
    // A plateau of the band has no direction (MNPR hazard 2: normalize(0) is NaN).
    if (glen < 1e-5) {
        return c;
    }
    let g = vec2<f32>(gx, gy) / glen;
    var rgb = c.rgb;
    var alpha = c.a;
    if (go > 0.1) {
        // Overlap: walk across the edge, at most p pixels, until the colour changes, then mix
        // the two washes.
        var mixed = false;
        var stopped = false;
        for (var o = 1; o <= rules.steps; o = o + 1) {
            if (go < f32(o)) {
                stopped = true;
                break;
            }
            let dest = sample_bilinear(color, uv + f32(o) * g * frame.texel);
            if (length(dest - c) > rules.color_difference) {
                if (length(dest.rgb - params.substrate_color.rgb) >= 0.1) {
                    rgb = mix_ryb(rgb, dest.rgb);
                }
                mixed = true;
                break;
            }
        }
        if (!mixed && !stopped) {
            let dest = sample_bilinear(color, uv - g * frame.texel);
            rgb = mix_ryb(rgb, dest.rgb);
        }
    } else {
        var gap = false;
        if (params.rules == 1u) {
            // MNPR: near the edge, or where the band continues across, the paper shows. Its
            // walk compares |p| with o / R, so the width barely depends on p.
            gap = e > 2.0 * threshold;
            if (!gap) {
                for (var o = 1; o <= rules.steps; o = o + 1) {
                    if (abs(go) < f32(o) / f32(r)) {
                        break;
                    }
                    if (load_uv(edges, uv + f32(o) * g * frame.texel).b > threshold) {
                        gap = true;
                        break;
                    }
                }
            }
        } else {
            // Algorithm 1: on the direct (unwidened) edge the paper shows; elsewhere walk up
            // to |p| pixels across the edge and open a gap if another wash is reached.
            gap = e4.r > 0.7;
            if (!gap) {
                for (var o = 1; o <= rules.steps; o = o + 1) {
                    if (abs(go) < f32(o)) {
                        break;
                    }
                    let dest = sample_bilinear(color, uv + f32(o) * g * frame.texel);
                    if (length(dest - c) > rules.color_difference) {
                        gap = true;
                        break;
                    }
                }
            }
        }
        if (gap) {
            rgb = params.substrate_color.rgb;
            if (params.gap_mode == 1u) {
                alpha = 0.0;
            }
        }
    }
    return vec4<f32>(rgb, alpha);
}
