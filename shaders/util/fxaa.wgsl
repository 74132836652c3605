#import atelier::sampling::sample_bilinear
#import atelier::frame::frame

struct Params {
    quality: u32,
    subpixel: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;


const EDGE_THRESHOLD_MIN: f32 = 0.0312;
const EDGE_THRESHOLD: f32 = 0.125;
const STEPS: array<f32, 12> = array<f32, 12>(1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0);

fn fxaa_luma(c: vec3<f32>) -> f32 {
    return sqrt(max(dot(c, vec3<f32>(0.299, 0.587, 0.114)), 0.0));
}

fn luma_at(uv: vec2<f32>) -> f32 {
    return fxaa_luma(sample_bilinear(color, uv).rgb);
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let center = sample_bilinear(color, uv);
    if (params.quality == 0u) {
        return center;
    }
    let t = frame.texel;
    let m = fxaa_luma(center.rgb);
    let n = luma_at(uv + vec2<f32>(0.0, -t.y));
    let s = luma_at(uv + vec2<f32>(0.0, t.y));
    let e = luma_at(uv + vec2<f32>(t.x, 0.0));
    let w = luma_at(uv + vec2<f32>(-t.x, 0.0));
    let lo = min(m, min(min(n, s), min(e, w)));
    let hi = max(m, max(max(n, s), max(e, w)));
    let range = hi - lo;
    if (range < max(EDGE_THRESHOLD_MIN, hi * EDGE_THRESHOLD)) {
        return center;
    }
    let nw = luma_at(uv + vec2<f32>(-t.x, -t.y));
    let ne = luma_at(uv + vec2<f32>(t.x, -t.y));
    let sw = luma_at(uv + vec2<f32>(-t.x, t.y));
    let se = luma_at(uv + vec2<f32>(t.x, t.y));
    let edge_h = abs(n + s - 2.0 * m) * 2.0 + abs(ne + se - 2.0 * e) + abs(nw + sw - 2.0 * w);
    let edge_v = abs(e + w - 2.0 * m) * 2.0 + abs(ne + nw - 2.0 * n) + abs(se + sw - 2.0 * s);
    let horizontal = edge_h >= edge_v;

    // The side of the edge with the larger gradient.
    var step_len = select(t.x, t.y, horizontal);
    let l1 = select(w, n, horizontal);
    let l2 = select(e, s, horizontal);
    let g1 = l1 - m;
    let g2 = l2 - m;
    var local_avg = 0.5 * (l2 + m);
    if (abs(g1) >= abs(g2)) {
        step_len = -step_len;
        local_avg = 0.5 * (l1 + m);
    }
    let gradient_scaled = 0.25 * max(abs(g1), abs(g2));

    // Search along the edge in both directions for its ends.
    var edge_uv = uv;
    let along = select(vec2<f32>(0.0, t.y), vec2<f32>(t.x, 0.0), horizontal);
    if (horizontal) {
        edge_uv.y = edge_uv.y + 0.5 * step_len;
    } else {
        edge_uv.x = edge_uv.x + 0.5 * step_len;
    }
    var uv_n = edge_uv - along;
    var uv_p = edge_uv + along;
    var end_n = luma_at(uv_n) - local_avg;
    var end_p = luma_at(uv_p) - local_avg;
    var done_n = abs(end_n) >= gradient_scaled;
    var done_p = abs(end_p) >= gradient_scaled;
    for (var i = 0; i < 12; i = i + 1) {
        if (done_n && done_p) {
            break;
        }
        if (!done_n) {
            uv_n = uv_n - along * STEPS[i];
            end_n = luma_at(uv_n) - local_avg;
            done_n = abs(end_n) >= gradient_scaled;
        }
        if (!done_p) {
            uv_p = uv_p + along * STEPS[i];
            end_p = luma_at(uv_p) - local_avg;
            done_p = abs(end_p) >= gradient_scaled;
        }
    }
    let dist_n = select(uv.y - uv_n.y, uv.x - uv_n.x, horizontal);
    let dist_p = select(uv_p.y - uv.y, uv_p.x - uv.x, horizontal);
    let nearer_n = dist_n < dist_p;
    let dist = min(dist_n, dist_p);
    let span = max(dist_n + dist_p, 1e-8);
    let centre_below = (m - local_avg) < 0.0;
    let end = select(end_p, end_n, nearer_n);
    var offset = 0.0;
    if ((end < 0.0) != centre_below) {
        offset = 0.5 - dist / span;
    }
    // Sub-pixel aliasing: how much the centre differs from its neighbourhood.
    let avg = (2.0 * (n + s + e + w) + nw + ne + sw + se) / 12.0;
    let s1 = clamp(abs(avg - m) / range, 0.0, 1.0);
    let s2 = (3.0 - 2.0 * s1) * s1 * s1;
    let sub = s2 * s2 * clamp(params.subpixel, 0.0, 1.0);
    let final_offset = max(offset, sub);
    var out_uv = uv;
    if (horizontal) {
        out_uv.y = out_uv.y + final_offset * step_len;
    } else {
        out_uv.x = out_uv.x + final_offset * step_len;
    }
    return vec4<f32>(sample_bilinear(color, out_uv).rgb, center.a);
}
