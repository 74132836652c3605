#import atelier::sampling::{load_uv, sample_bilinear}

struct Params {
    intensity: f32,
    substrate_color: vec4<f32>,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var edges: texture_2d<f32>;
@group(0) @binding(3) var edge_ctrl: texture_2d<f32>;

// The edge-darkening exponent E_d >= 0 of a pixel.
fn darkening(c: vec3<f32>, e: vec4<f32>, control: f32) -> f32 {
    // Positive control amplifies up to 6x at 1; negative fades to none at -1 (and stays none
    // beyond, so the exponent never drops below 1).
    var k = control;
    if (k > 0.0) {
        k = k * 5.0;
    }
    var d = max(e.g, 0.0) * max(params.intensity, 0.0) * max(1.0 + k, 0.0);
    d = d * clamp(5.0 * length(c - params.substrate_color.rgb), 0.0, 1.0);
    d = d * clamp(1.0 - 3.0 * e.a, 0.0, 1.0);
    return min(d, 1e4);
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    // Bilinear: the watercolor filters may run at a lower resolution (draft tier).
    let d = darkening(c.rgb, sample_bilinear(edges, uv), load_uv(edge_ctrl, uv).r);
    // C^(1 + E_d). Negative colours (possible in float targets) darken as 0; values above 1
    // (unclamped highlights) are left alone, where the power law would brighten them.
    let darkened = pow(clamp(c.rgb, vec3<f32>(1e-8), vec3<f32>(1.0)), vec3<f32>(1.0 + d));
    let rgb = select(darkened, c.rgb, c.rgb > vec3<f32>(1.0));
    return vec4<f32>(rgb, c.a);
}
