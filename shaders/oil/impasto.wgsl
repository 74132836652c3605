#import atelier::sampling::load_uv
#import atelier::frame::frame

struct Params {
    impasto: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var noise: texture_2d<f32>;
@group(0) @binding(2) var color: texture_2d<f32>;
@group(0) @binding(3) var canvas: texture_2d<f32>;
@group(0) @binding(4) var pigment_ctrl: texture_2d<f32>;

fn stroke_height(uv: vec2<f32>) -> f32 {
    let thickness = clamp(1.0 + load_uv(pigment_ctrl, uv).g, 0.0, 4.0);
    return clamp(load_uv(noise, uv).r, 0.0, 1.0) * thickness;
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let dx = vec2<f32>(frame.texel.x, 0.0);
    let dy = vec2<f32>(0.0, frame.texel.y);
    // Relief in the substrate's units: at impasto 60 a height step of 0.1 per pixel (typical
    // across flow-smoothed noise) tilts the surface by 0.04, a ridge of paint rather than grit.
    let k = clamp(params.impasto, -1e3, 1e3) / 100.0;
    let paint = clamp(load_uv(color, uv).a, 0.0, 1.0);
    // The gradient is of the strokes alone, then scaled by the paint mask: the mask's own
    // border (a silhouette, a gap) would otherwise become a ridge modulated by the noise,
    // a ragged fringe of highlights and shadows.
    let gx = stroke_height(uv + dx) - stroke_height(uv - dx);
    let gy = stroke_height(uv + dy) - stroke_height(uv - dy);
    let c = load_uv(canvas, uv);
    let strokes = vec3<f32>(0.5 - k * paint * gx, 0.5 + k * paint * gy, 0.5 + 0.5 * paint * stroke_height(uv));
    // Paint covers the canvas: where there is paint, its relief replaces the weave.
    let s = mix(c.rgb, strokes, paint);
    return vec4<f32>(clamp(s, vec3<f32>(-4.0), vec3<f32>(5.0)), 0.0);
}
