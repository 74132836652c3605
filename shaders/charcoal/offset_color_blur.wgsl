#import atelier::sampling::load_uv
#import atelier::frame::frame

struct Params {
    reach: f32,
    extent: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var offset: texture_2d<f32>;
@group(0) @binding(3) var horizontal: texture_2d<f32>;

// MNPR's loop cap.
const MAX_RADIUS: i32 = 100;

fn blur(src: texture_2d<f32>, uv: vec2<f32>, dir: vec2<f32>) -> vec4<f32> {
    let mixing = clamp(load_uv(offset, uv).r, -1.0, 1.0);
    let radius = clamp(i32((2.0 - mixing) * params.reach * frame.scale), 1, MAX_RADIUS);
    let sigma = 0.5 * f32(radius);
    // MNPR's kernel stops at the radius, 2 sigma; `extent` (in sigmas) reaches further.
    let reach = clamp(i32(ceil(0.5 * clamp(params.extent, 2.0, 4.0) * f32(radius))), 1, 2 * MAX_RADIUS);
    var sum = load_uv(src, uv);
    var total = 1.0;
    for (var o = 1; o < reach; o = o + 1) {
        let x = f32(o);
        let w = exp(-0.5 * x * x / (sigma * sigma));
        let a = clamp(uv + x * dir, vec2<f32>(0.0), vec2<f32>(1.0));
        let b = clamp(uv - x * dir, vec2<f32>(0.0), vec2<f32>(1.0));
        sum = sum + w * (load_uv(src, a) + load_uv(src, b));
        total = total + 2.0 * w;
    }
    return sum / total;
}

@fragment
fn fs_horizontal(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return blur(color, uv, vec2<f32>(frame.texel.x, 0.0));
}

@fragment
fn fs_vertical(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return blur(horizontal, uv, vec2<f32>(0.0, frame.texel.y));
}
