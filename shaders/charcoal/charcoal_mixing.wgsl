#import atelier::sampling::{load_uv, sample_bilinear}
#import atelier::color::luma

@group(0) @binding(0) var color: texture_2d<f32>;
@group(0) @binding(1) var blend: texture_2d<f32>;
@group(0) @binding(2) var offset: texture_2d<f32>;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let m = clamp(load_uv(offset, uv).r, -4.0, 4.0);
    let t = clamp(m * pow(3.0, m + 1.0), 0.0, 1.0);
    // Bilinear: the mixing blur may run at a lower resolution (draft tier).
    let mixed = mix(c, sample_bilinear(blend, uv), t);
    return select(c, mixed, luma(mixed.rgb) < luma(c.rgb));
}
