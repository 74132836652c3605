#import atelier::sampling::load_uv
#import atelier::frame::frame

struct Params {
    radius: f32,
    sectors: u32,
    sharpness: f32,
    eccentricity: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var flow: texture_2d<f32>;

// Polynomial sector weights (TPCG 2010): zeta and eta shape the sectors; the radial falloff
// exp(-3.125 |p|^2) stands in for the Gaussian of the original kernel texture.
const ZETA: f32 = 0.33;
const ETA: f32 = 3.77;
// Half-extent of the sampling box, in pixels (radius 20 at the ellipse's longest, 2x).
const MAX_EXTENT: i32 = 40;

fn lobe(along: f32, across: f32) -> f32 {
    let v = max(ZETA + along - ETA * across * across, 0.0);
    return v * v;
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let centre = load_uv(color, uv);
    let f = load_uv(flow, uv);
    var t = f.xy;
    if (dot(t, t) < 1e-12) {
        t = vec2<f32>(0.0, 1.0);
    }
    t = normalize(t);
    let anisotropy = clamp(f.z, 0.0, 1.0);
    let alpha = max(params.eccentricity, 0.01);
    let r = clamp(params.radius, 0.5, 20.0) * frame.scale;
    // Ellipse semi-axes along and across the flow.
    let a = r * clamp((alpha + anisotropy) / alpha, 0.1, 2.0);
    let b = r * clamp(alpha / (alpha + anisotropy), 0.1, 2.0);
    let cos_p = t.x;
    let sin_p = t.y;
    let ext_x = min(i32(ceil(sqrt(a * a * cos_p * cos_p + b * b * sin_p * sin_p))), MAX_EXTENT);
    let ext_y = min(i32(ceil(sqrt(a * a * sin_p * sin_p + b * b * cos_p * cos_p))), MAX_EXTENT);
    let eight = params.sectors != 0u;

    var mean: array<vec3<f32>, 8>;
    var square: array<vec3<f32>, 8>;
    var weight: array<f32, 8>;
    for (var k = 0; k < 8; k = k + 1) {
        mean[k] = vec3<f32>(0.0);
        square[k] = vec3<f32>(0.0);
        weight[k] = 0.0;
    }
    for (var j = -ext_y; j <= ext_y; j = j + 1) {
        for (var i = -ext_x; i <= ext_x; i = i + 1) {
            let d = vec2<f32>(f32(i), f32(j));
            // Into the ellipse's frame, scaled to the unit disc.
            let p = vec2<f32>((cos_p * d.x + sin_p * d.y) / a, (-sin_p * d.x + cos_p * d.y) / b);
            let p2 = dot(p, p);
            if (p2 > 1.0) {
                continue;
            }
            let c = load_uv(color, clamp(uv + d * frame.texel, vec2<f32>(0.0), vec2<f32>(1.0))).rgb;
            var w: array<f32, 8>;
            w[0] = lobe(p.x, p.y);
            w[1] = lobe(-p.x, p.y);
            w[2] = lobe(p.y, p.x);
            w[3] = lobe(-p.y, p.x);
            var total = w[0] + w[1] + w[2] + w[3];
            if (eight) {
                let q = vec2<f32>(p.x - p.y, p.x + p.y) * 0.70710678;
                w[4] = lobe(q.x, q.y);
                w[5] = lobe(-q.x, q.y);
                w[6] = lobe(q.y, q.x);
                w[7] = lobe(-q.y, q.x);
                total = total + w[4] + w[5] + w[6] + w[7];
            } else {
                w[4] = 0.0;
                w[5] = 0.0;
                w[6] = 0.0;
                w[7] = 0.0;
            }
            if (total <= 1e-8) {
                continue;
            }
            let g = exp(-3.125 * p2) / total;
            for (var k = 0; k < 8; k = k + 1) {
                let wk = w[k] * g;
                mean[k] = mean[k] + wk * c;
                square[k] = square[k] + wk * c * c;
                weight[k] = weight[k] + wk;
            }
        }
    }
    // Each sector's mean, weighted by its uniformity: 1 / (1 + (255 variance)^(q/2)). The
    // variance is taken as |E[c^2] - m^2| (it can cancel slightly below zero in floats).
    let q = clamp(params.sharpness, 1.0, 16.0);
    var sum = vec3<f32>(0.0);
    var total_w = 0.0;
    for (var k = 0; k < 8; k = k + 1) {
        if (weight[k] <= 1e-8) {
            continue;
        }
        let m = mean[k] / weight[k];
        let v = abs(square[k] / weight[k] - m * m);
        let variance = min(v.r + v.g + v.b, 1e3);
        // The base is bounded so that the power stays finite at q = 16.
        let wk = 1.0 / (1.0 + pow(min(255.0 * variance, 1e4), 0.5 * q));
        sum = sum + wk * m;
        total_w = total_w + wk;
    }
    if (total_w <= 1e-12) {
        return centre;
    }
    return vec4<f32>(sum / total_w, centre.a);
}
