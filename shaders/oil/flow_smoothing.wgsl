#import atelier::sampling::{load_uv, sample_bilinear}
#import atelier::frame::frame

struct Params {
    sigma: f32,
    edge_threshold: f32,
    step: f32,
    max_turn: f32,
    depth_threshold: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var flow: texture_2d<f32>;
@group(0) @binding(2) var color: texture_2d<f32>;
@group(0) @binding(3) var mask: texture_2d<f32>;
@group(0) @binding(4) var edges: texture_2d<f32>;
@group(0) @binding(5) var abstraction_ctrl: texture_2d<f32>;
@group(0) @binding(6) var depth: texture_2d<f32>;

// Steps each way (2 sigma at sigma 20, doubled by the stroke-length control, at step 1/2).
const MAX_STEPS: i32 = 160;

struct Outputs {
    @location(0) color: vec4<f32>,
    @location(1) mask: f32,
};

fn tangent_at(uv: vec2<f32>) -> vec2<f32> {
    let t = load_uv(flow, uv).xy;
    let len = length(t);
    if (len < 1e-6) {
        return vec2<f32>(0.0, 1.0);
    }
    return t / len;
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> Outputs {
    let length_ctrl = clamp(1.0 + load_uv(abstraction_ctrl, uv).b, 0.0, 2.0);
    let sigma = max(params.sigma * length_ctrl * frame.scale, 1e-3);
    let step = clamp(params.step, 0.25, 8.0);
    let steps = min(i32(ceil(2.0 * sigma / step)), MAX_STEPS);
    var sum_c = load_uv(color, uv);
    var sum_m = load_uv(mask, uv).r;
    var total = 1.0;
    let t0 = tangent_at(uv);
    // A stroke ends where the flow turns sharply (a corner of the form) or the surface jumps
    // in depth (a silhouette), not only at strong edges.
    let min_cos = cos(radians(clamp(params.max_turn, 0.0, 180.0)));
    let depth0 = load_uv(depth, uv).r;
    // Measured against the edge where the curve starts: a curve that starts on an edge runs
    // along it (the flow is tangent to edges) instead of stopping at once, which would leave
    // the edge's pixels unsmoothed, a line of raw noise along every contour.
    let edge_stop = max(params.edge_threshold, load_uv(edges, uv).r + 0.25);
    // Both directions along the curve: +t0 and -t0.
    for (var side = 0; side < 2; side = side + 1) {
        var p = uv;
        var dir = select(-t0, t0, side == 0);
        for (var s = 1; s <= steps; s = s + 1) {
            var t = tangent_at(p);
            // Eigenvectors have no sign: keep the one that continues the curve.
            if (dot(t, dir) < 0.0) {
                t = -t;
            }
            if (dot(t, dir) < min_cos) {
                break;
            }
            dir = t;
            p = p + dir * frame.texel * step;
            if (any(p < vec2<f32>(0.0)) || any(p > vec2<f32>(1.0))) {
                break;
            }
            if (params.edge_threshold < 1.0 && load_uv(edges, p).r > edge_stop) {
                break;
            }
            if (params.depth_threshold > 0.0 && abs(load_uv(depth, p).r - depth0) > params.depth_threshold) {
                break;
            }
            let x = f32(s) * step;
            let w = exp(-0.5 * x * x / (sigma * sigma));
            sum_c = sum_c + w * sample_bilinear(color, p);
            sum_m = sum_m + w * sample_bilinear(mask, p).r;
            total = total + w;
        }
    }
    return Outputs(sum_c / total, sum_m / total);
}
