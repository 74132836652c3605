#import atelier::sampling::load_uv
#import atelier::frame::frame

struct Params {
    sigma: f32,
    fidelity: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var tensor: texture_2d<f32>;
@group(0) @binding(2) var edges: texture_2d<f32>;
@group(0) @binding(3) var abstraction_ctrl: texture_2d<f32>;
@group(0) @binding(4) var horizontal: texture_2d<f32>;

const MAX_RADIUS: i32 = 64;

fn smooth_1d(src: texture_2d<f32>, uv: vec2<f32>, dir: vec2<f32>) -> vec4<f32> {
    let width = clamp(1.0 + load_uv(abstraction_ctrl, uv).r, 0.0, 4.0);
    let sigma = max(params.sigma * width * frame.scale, 1e-3);
    let radius = min(i32(ceil(2.0 * sigma)), MAX_RADIUS);
    let fidelity = clamp(params.fidelity, 0.0, 1.2);
    var sum = load_uv(src, uv);
    var total = 1.0;
    for (var i = -radius; i <= radius; i = i + 1) {
        if (i == 0) {
            continue;
        }
        let p = clamp(uv + f32(i) * dir, vec2<f32>(0.0), vec2<f32>(1.0));
        let x = f32(i);
        let edge = clamp(load_uv(edges, p).r, 0.0, 1.0);
        let w = exp(-0.5 * x * x / (sigma * sigma)) * max(1.0 - fidelity * edge, 0.0);
        sum = sum + w * load_uv(src, p);
        total = total + w;
    }
    return sum / total;
}

@fragment
fn fs_horizontal(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return smooth_1d(tensor, uv, vec2<f32>(frame.texel.x, 0.0));
}

@fragment
fn fs_vertical(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return smooth_1d(horizontal, uv, vec2<f32>(0.0, frame.texel.y));
}
