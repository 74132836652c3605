#import atelier::sampling::load_clamped
#import atelier::frame::frame

@group(0) @binding(0) var lab: texture_2d<f32>;

// Optimized Scharr weights (outer 46.84/256, centre 1 - 2 outer), halved: the derivative of
// a unit ramp is 1 per pixel.
const OUTER: f32 = 0.18296875;
const CENTRE: f32 = 0.6340625;

fn at(p: vec2<i32>, scale: vec2<f32>) -> vec3<f32> {
    return load_clamped(lab, vec2<i32>((vec2<f32>(p) + 0.5) * scale)).rgb;
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let s = vec2<f32>(textureDimensions(lab)) / frame.target_size;
    let p = vec2<i32>(floor(pos.xy));
    let dx = 0.5 * (OUTER * (at(p + vec2<i32>(1, -1), s) - at(p + vec2<i32>(-1, -1), s))
        + CENTRE * (at(p + vec2<i32>(1, 0), s) - at(p + vec2<i32>(-1, 0), s))
        + OUTER * (at(p + vec2<i32>(1, 1), s) - at(p + vec2<i32>(-1, 1), s)));
    let dy = 0.5 * (OUTER * (at(p + vec2<i32>(-1, 1), s) - at(p + vec2<i32>(-1, -1), s))
        + CENTRE * (at(p + vec2<i32>(0, 1), s) - at(p + vec2<i32>(0, -1), s))
        + OUTER * (at(p + vec2<i32>(1, 1), s) - at(p + vec2<i32>(1, -1), s)));
    return vec4<f32>(dot(dx, dx), dot(dx, dy), dot(dy, dy), 0.0);
}
