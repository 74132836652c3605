#import atelier::frame::frame

struct Params {
    scale: f32,
    seed: i32,
};

@group(0) @binding(0) var<uniform> params: Params;

fn hash(p: vec2<i32>, seed: i32) -> f32 {
    var h = bitcast<u32>(p.x) * 0x8da6b343u ^ bitcast<u32>(p.y) * 0xd8163841u ^ bitcast<u32>(seed) * 0xcb1ab31fu;
    h = h ^ (h >> 15u);
    h = h * 0x2c1b3c6du;
    h = h ^ (h >> 12u);
    h = h * 0x297a2d39u;
    h = h ^ (h >> 15u);
    return f32(h) / 4294967295.0;
}

fn cell_noise(render_px: vec2<f32>) -> f32 {
    let scale = clamp(params.scale, 0.01, 64.0);
    return hash(vec2<i32>(floor(render_px * scale)), params.seed);
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) f32 {
    let render_px = pos.xy / max(frame.scale, 1e-6);
    // 3x3 Gaussian pre-smoothing, sigma 0.5 px (weights 0.0113, 0.0838, 0.6193).
    let k = array<f32, 3>(0.1065, 0.7870, 0.1065);
    var sum = 0.0;
    for (var j = 0; j < 3; j = j + 1) {
        for (var i = 0; i < 3; i = i + 1) {
            sum = sum + k[i] * k[j] * cell_noise(render_px + vec2<f32>(f32(i - 1), f32(j - 1)));
        }
    }
    return sum;
}
