#import atelier::sampling::{load_uv, sample_bilinear}

struct Params {
    strength: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var bleeding: texture_2d<f32>;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    // Bilinear: the watercolor filters may run at a lower resolution (draft tier).
    let b = sample_bilinear(bleeding, uv);
    // A mask of 0.2 already shows the full bled colour (MNPR: saturate(5 a)).
    let t = clamp(5.0 * b.a, 0.0, 1.0) * clamp(params.strength, 0.0, 1.0);
    let alpha = min(c.a + clamp(b.a, 0.0, 1.0) * clamp(params.strength, 0.0, 1.0), 1.0);
    return vec4<f32>(mix(c.rgb, b.rgb, t), alpha);
}
