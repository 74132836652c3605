#import atelier::sampling::{load_uv, sample_bilinear}
#import atelier::ryb::mix_ryb
#import atelier::frame::frame

struct Params {
    width: i32,
    gap_mode: u32,
    substrate_color: vec4<f32>,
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

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let e4 = load_uv(edges, uv);
    let e = e4.b;
    let r = clamp(i32(round(f32(params.width) * frame.scale)), 1, MAX_STEPS);
    let go = load_uv(edge_ctrl, uv).b * f32(r);
    let threshold = 1.0 / f32(r);
    // Only painted, un-bled pixels on an edge.
    if (c.a <= 0.1 || e4.a >= 0.01 || e <= 0.1 || abs(go) <= 0.1) {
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
        // Overlap: walk across the edge until the colour changes, then mix the two washes.
        var mixed = false;
        var stopped = false;
        for (var o = 1; o < r; o = o + 1) {
            if (go < f32(o)) {
                stopped = true;
                break;
            }
            let dest = sample_bilinear(color, uv + f32(o) * g * frame.texel);
            if (length(dest - c) > 0.33) {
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
        // Gap: near the edge, or where the band continues across, the paper shows.
        var gap = e > 2.0 * threshold;
        if (!gap) {
            for (var o = 1; o < r; o = o + 1) {
                if (abs(go) < f32(o) / f32(r)) {
                    break;
                }
                if (load_uv(edges, uv + f32(o) * g * frame.texel).b > threshold) {
                    gap = true;
                    break;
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
