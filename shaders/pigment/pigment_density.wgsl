#import atelier::sampling::load_uv

struct Params {
    substrate_color: vec4<f32>,
    dilution: f32,
    paint_mask: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var pigment_ctrl: texture_2d<f32>;

// |C|^d with the limits taken exactly: pow(0, d) is undefined in WGSL (MNPR hazard 4), and a
// base kept off zero (1e-6) brightens pure black (to 0.027 at d = 0.07). 0^d is 0 for d > 0
// and 1 at d = 0, the limit of x^0.
fn concentrate(c: vec3<f32>, d: f32) -> vec3<f32> {
    let a = abs(c);
    let p = pow(max(a, vec3<f32>(1e-30)), vec3<f32>(d));
    let at_zero = select(vec3<f32>(0.0), vec3<f32>(1.0), d <= 0.0);
    return select(p, at_zero, a == vec3<f32>(0.0));
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let density = load_uv(pigment_ctrl, uv).b;
    // Eq. 5.1 with d = density + 1: C^d, faded towards the paper by d when d < 1. Densities
    // below -1 are bare paper (the fade factor is 0), so the exponent never goes negative.
    let d = max(density + 1.0, 0.0);
    let concentrated = concentrate(c.rgb, d);
    let fade = clamp(1.0 + params.dilution * density, 0.0, 1.0);
    let rgb = mix(params.substrate_color.rgb, concentrated, fade);
    // MNPR's oil variant (O2) also updates the paint mask carried in alpha: denser pigment
    // closes gaps, diluted pigment opens the canvas.
    let alpha = select(c.a, clamp(c.a + density, 0.0, 1.0), params.paint_mask != 0u);
    return vec4<f32>(rgb, alpha);
}
