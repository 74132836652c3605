#import atelier::sampling::load_uv
#import atelier::color::luma

struct Params {
    pigment_density: f32,
    dry_brush_threshold: f32,
    substrate_color: vec4<f32>,
    granulation: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var substrate: texture_2d<f32>;
@group(0) @binding(3) var pigment_ctrl: texture_2d<f32>;

// Default granulation everywhere (d_min of eq. 5.4).
const D_MIN: f32 = 0.2;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    if (c.a < 0.01) {
        return c;
    }
    let h = load_uv(substrate, uv).b;
    let application = load_uv(pigment_ctrl, uv).g;
    // Dry-brush (eq. 5.3, case 1) where the brush does not reach into the paper: a_fx =
    // -application is above the height. The blend factor is saturated (MNPR).
    let depth = h + application;
    if (depth < 0.0) {
        let t = clamp(abs(depth) * params.dry_brush_threshold, 0.0, 1.0);
        // Where the paper shows, there is no paint (the oil pipeline's paint mask in alpha).
        return vec4<f32>(mix(c.rgb, params.substrate_color.rgb, t), c.a * (1.0 - t));
    }
    if (params.granulation == 0u) {
        return c;
    }
    // Granulation (eqs. 5.4, 5.5, 5.3 case 2): more density in bright colours and valleys.
    var d = abs(application) + D_MIN;
    d = d * (3.0 * clamp(luma(c.rgb), 0.0, 1.0) + 1.0);
    // Paper above height 1 (roughness above 1 scales heights past [0, 1]) is a peak, where
    // granulation adds nothing: with (1 - h) < 0 the exponent would drop below 1 and brighten.
    d = 1.0 + d * params.pigment_density * max(1.0 - h, 0.0);
    // The exponent stays in [1, 64]: granulation only ever concentrates pigment; a negative
    // density would otherwise invert the tones or raise 0 to a negative power (MNPR hazard 5).
    d = clamp(d, 1.0, 64.0);
    // Values above 1 (unclamped highlights) are left alone: the power law would brighten them
    // and could overflow the 16-bit target.
    let powered = pow(clamp(abs(c.rgb), vec3<f32>(1e-6), vec3<f32>(1.0)), vec3<f32>(d));
    let granulated = select(powered, c.rgb, abs(c.rgb) > vec3<f32>(1.0));
    // Paper-coloured pixels do not granulate (MNPR).
    let fade = clamp(5.0 * length(c.rgb - params.substrate_color.rgb), 0.0, 1.0);
    return vec4<f32>(mix(c.rgb, granulated, fade), c.a);
}
