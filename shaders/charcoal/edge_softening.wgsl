#import atelier::sampling::load_uv
#import atelier::frame::frame

@group(0) @binding(0) var color: texture_2d<f32>;
@group(0) @binding(1) var edges: texture_2d<f32>;
@group(0) @binding(2) var edge_ctrl: texture_2d<f32>;
@group(0) @binding(3) var blurred_h: texture_2d<f32>;
@group(0) @binding(4) var softening_h: texture_2d<f32>;

// MNPR's 15 weights (a Gaussian of sigma about 7, sum 1), centre last.
const W: array<f32, 8> = array<f32, 8>(0.048277, 0.055112, 0.061647, 0.067566, 0.07256, 0.076352, 0.078721, 0.079527);

struct Outputs {
    @location(0) blurred: vec4<f32>,
    @location(1) softening: f32,
};

fn weight(k: i32) -> f32 {
    return W[7 - abs(k)];
}

fn tap(uv: vec2<f32>, k: i32, dir: vec2<f32>) -> vec2<f32> {
    return clamp(uv + f32(k) * dir, vec2<f32>(0.0), vec2<f32>(1.0));
}

@fragment
fn fs_horizontal(@location(0) uv: vec2<f32>) -> Outputs {
    // MNPR's taps are pixels of the render: a tier at another scale spaces them by it.
    let dir = vec2<f32>(frame.texel.x, 0.0) * frame.scale;
    var c = vec4<f32>(0.0);
    var m = 0.0;
    for (var k = -7; k <= 7; k = k + 1) {
        let p = tap(uv, k, dir);
        c = c + weight(k) * load_uv(color, p);
        let e = clamp(load_uv(edges, p).r, 0.0, 1.0);
        m = m + weight(k) * clamp(load_uv(edge_ctrl, p).r, -4.0, 4.0) * 5.0 * pow(e, 5.0);
    }
    return Outputs(c, m);
}

@fragment
fn fs_vertical(@location(0) uv: vec2<f32>) -> Outputs {
    let dir = vec2<f32>(0.0, frame.texel.y) * frame.scale;
    var c = vec4<f32>(0.0);
    var m = 0.0;
    for (var k = -7; k <= 7; k = k + 1) {
        let p = tap(uv, k, dir);
        c = c + weight(k) * load_uv(blurred_h, p);
        m = m + weight(k) * load_uv(softening_h, p).r;
    }
    return Outputs(c, m);
}
