#import atelier::sampling::load_uv
#import atelier::color::luma

struct Params {
    threshold: f32,
    substrate_color: vec4<f32>,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var diffuse: texture_2d<f32>;
@group(0) @binding(3) var substrate: texture_2d<f32>;
@group(0) @binding(4) var pigment_ctrl: texture_2d<f32>;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let paper = params.substrate_color.rgb;
    if (length(c.rgb - paper) <= 0.01) {
        return c;
    }
    let t = clamp(params.threshold, 0.0, 1.0);
    let h = load_uv(substrate, uv).b;
    let application = clamp(luma(load_uv(diffuse, uv).rgb) - load_uv(pigment_ctrl, uv).g, 0.0, 1.0);
    let d = h - application;
    if (d > 0.0) {
        // The exponent stays positive (MNPR hazard 14) and the base non-negative.
        let k = clamp((1.0 - t) + 2.0 * d, 0.05, 16.0);
        let darker = pow(clamp(c.rgb, vec3<f32>(1e-6), vec3<f32>(1.0)), vec3<f32>(k));
        return vec4<f32>(select(darker, c.rgb, c.rgb > vec3<f32>(1.0)), c.a);
    }
    // Saturated, so the paper colour is never overshot (MNPR's factor reaches 2.5).
    return vec4<f32>(mix(c.rgb, paper, clamp(-d * 5.0 * t, 0.0, 1.0)), c.a);
}
