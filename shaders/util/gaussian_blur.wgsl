#import atelier::sampling::load_clamped
#import atelier::frame::frame

struct Params {
    sigma: f32,
    extent: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var horizontal: texture_2d<f32>;

// Kernel radius cap so that an absurd sigma cannot stall the GPU.
const MAX_RADIUS: i32 = 128;

// One direction of the blur, in the source's own pixels: sigma is given in pixels of the full
// render and scaled to the source, so every tier blurs the same amount on screen.
fn blur(src: texture_2d<f32>, uv: vec2<f32>, dir: vec2<i32>) -> vec4<f32> {
    let src_size = vec2<f32>(textureDimensions(src));
    let center = vec2<i32>(floor(uv * src_size));
    let sigma = max(params.sigma * src_size.x / max(frame.render_size.x, 1.0), 1e-3);
    let radius = min(i32(ceil(sigma * params.extent)), MAX_RADIUS);
    var sum = vec4<f32>(0.0);
    var weight = 0.0;
    for (var i = -radius; i <= radius; i = i + 1) {
        let x = f32(i);
        let w = exp(-0.5 * x * x / (sigma * sigma));
        sum = sum + w * load_clamped(src, center + dir * i);
        weight = weight + w;
    }
    // The centre tap has weight 1, so the division is safe at every sigma.
    return sum / weight;
}

@fragment
fn fs_horizontal(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return blur(color, uv, vec2<i32>(1, 0));
}

@fragment
fn fs_vertical(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return blur(horizontal, uv, vec2<i32>(0, 1));
}
