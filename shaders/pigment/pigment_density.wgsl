#import atelier::sampling::load_uv

struct Params {
    substrate_color: vec4<f32>,
    dilution: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var pigment_ctrl: texture_2d<f32>;

// Bases of the power laws are kept off zero: pow(0, 0) is undefined (MNPR hazard 4).
const TINY: f32 = 1e-6;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let density = load_uv(pigment_ctrl, uv).b;
    // Eq. 5.1 with d = density + 1: C^d, faded towards the paper by d when d < 1. Densities
    // below -1 are bare paper (the fade factor is 0), so the exponent never goes negative.
    let d = max(density + 1.0, 0.0);
    let concentrated = pow(max(abs(c.rgb), vec3<f32>(TINY)), vec3<f32>(d));
    let fade = clamp(1.0 + params.dilution * density, 0.0, 1.0);
    let rgb = mix(params.substrate_color.rgb, concentrated, fade);
    return vec4<f32>(rgb, c.a);
}
