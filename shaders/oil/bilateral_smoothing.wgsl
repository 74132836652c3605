#import atelier::sampling::load_uv
#import atelier::frame::frame

struct Params {
    sigma_spatial: f32,
    sigma_range: f32,
    full_2d: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var horizontal: texture_2d<f32>;

const MAX_RADIUS: i32 = 32;

fn bilateral(src: texture_2d<f32>, uv: vec2<f32>, dir: vec2<f32>) -> vec4<f32> {
    let sigma = max(params.sigma_spatial * frame.scale, 1e-3);
    let radius = min(i32(ceil(2.0 * sigma)), MAX_RADIUS);
    // A range sigma of 0 keeps only identical colours (the centre weight is always 1).
    let sr = max(params.sigma_range, 1e-4);
    let centre = load_uv(src, uv);
    var sum = centre;
    var total = 1.0;
    for (var i = -radius; i <= radius; i = i + 1) {
        if (i == 0) {
            continue;
        }
        let c = load_uv(src, clamp(uv + f32(i) * dir, vec2<f32>(0.0), vec2<f32>(1.0)));
        let d = c.rgb - centre.rgb;
        let x = f32(i);
        let w = exp(-0.5 * x * x / (sigma * sigma) - 0.5 * min(dot(d, d) / (sr * sr), 1e4));
        sum = sum + w * c;
        total = total + w;
    }
    return sum / total;
}

// The bilateral filter over the whole (2r+1)^2 square: its exact form. The separable passes
// approximate it (a bilateral weight does not factor into a row and a column), and differ
// from it most where colours change along both axes.
fn bilateral_2d(uv: vec2<f32>) -> vec4<f32> {
    let sigma = max(params.sigma_spatial * frame.scale, 1e-3);
    let radius = min(i32(ceil(2.0 * sigma)), MAX_RADIUS);
    let sr = max(params.sigma_range, 1e-4);
    let centre = load_uv(color, uv);
    var sum = vec4<f32>(0.0);
    var total = 0.0;
    for (var j = -radius; j <= radius; j = j + 1) {
        for (var i = -radius; i <= radius; i = i + 1) {
            let o = vec2<f32>(f32(i), f32(j));
            let c = load_uv(color, clamp(uv + o * frame.texel, vec2<f32>(0.0), vec2<f32>(1.0)));
            let d = c.rgb - centre.rgb;
            let w = exp(-0.5 * dot(o, o) / (sigma * sigma) - 0.5 * min(dot(d, d) / (sr * sr), 1e4));
            sum = sum + w * c;
            total = total + w;
        }
    }
    return sum / total;
}

@fragment
fn fs_horizontal(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    if (params.full_2d != 0u) {
        return bilateral_2d(uv);
    }
    return bilateral(color, uv, vec2<f32>(frame.texel.x, 0.0));
}

@fragment
fn fs_vertical(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    // The 2D kernel ran whole in the horizontal pass.
    if (params.full_2d != 0u) {
        return load_uv(horizontal, uv);
    }
    return bilateral(horizontal, uv, vec2<f32>(0.0, frame.texel.y));
}
