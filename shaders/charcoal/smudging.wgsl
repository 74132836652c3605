#import atelier::sampling::{load_uv, sample_bilinear}
#import atelier::color::luma

@group(0) @binding(0) var color: texture_2d<f32>;
@group(0) @binding(1) var blend: texture_2d<f32>;
@group(0) @binding(2) var blurred: texture_2d<f32>;
@group(0) @binding(3) var offset: texture_2d<f32>;

fn darker(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return select(b, a, luma(a.rgb) < luma(b.rgb));
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let o = load_uv(offset, uv);
    // Bilinear: the mixing blur may run at a lower resolution (draft tier).
    let b = sample_bilinear(blend, uv);
    // The pressure comes from the spread (depth-aware blurred) controls only. MNPR takes it
    // from the raw abstraction map inside the painted area, which ends at the object's
    // silhouette: the smudge then stops on a hard outline (a rectangle around a cylinder)
    // instead of fading out as a rubbed finger does.
    let pressure = clamp(o.r + o.g, 0.0, 2.0);
    // Clamped: MNPR lets the pressure reach 1.6 and overshoot (hazard 15).
    let p = clamp(pressure * 0.8, 0.0, 1.0);
    return mix(c, darker(b, load_uv(blurred, uv)), p);
}
