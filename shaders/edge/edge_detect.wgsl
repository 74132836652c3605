#import atelier::sampling::load_clamped
#import atelier::frame::frame

struct Params {
    depth_weight: f32,
    color_threshold: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var depth: texture_2d<f32>;

// Colour and depth at a texel of the target's grid (inputs may be at another resolution).
fn rgbd(p: vec2<i32>, scale: vec2<f32>, depth_scale: vec2<f32>) -> vec4<f32> {
    let c = load_clamped(color, vec2<i32>((vec2<f32>(p) + 0.5) * scale));
    let d = load_clamped(depth, vec2<i32>((vec2<f32>(p) + 0.5) * depth_scale)).r;
    return vec4<f32>(c.rgb, d);
}

struct Outputs {
    @location(0) edges: f32,
    @location(1) edge_data: vec4<f32>,
};

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> Outputs {
    let target_size = frame.target_size;
    let cs = vec2<f32>(textureDimensions(color)) / target_size;
    let ds = vec2<f32>(textureDimensions(depth)) / target_size;
    let p = vec2<i32>(floor(pos.xy));
    let tl = rgbd(p + vec2<i32>(-1, -1), cs, ds);
    let t = rgbd(p + vec2<i32>(0, -1), cs, ds);
    let tr = rgbd(p + vec2<i32>(1, -1), cs, ds);
    let l = rgbd(p + vec2<i32>(-1, 0), cs, ds);
    let r = rgbd(p + vec2<i32>(1, 0), cs, ds);
    let bl = rgbd(p + vec2<i32>(-1, 1), cs, ds);
    let b = rgbd(p + vec2<i32>(0, 1), cs, ds);
    let br = rgbd(p + vec2<i32>(1, 1), cs, ds);
    // Top row minus bottom row, left column minus right column.
    var gh = tl + 2.0 * t + tr - bl - 2.0 * b - br;
    var gv = tl - tr + 2.0 * l - 2.0 * r + bl - br;
    let w = vec4<f32>(1.0, 1.0, 1.0, params.depth_weight);
    gh = gh * w;
    gv = gv * w;
    // Components are bounded before squaring so that far depths (1e6) cannot overflow f32.
    let bound = vec4<f32>(1e4);
    gh = clamp(gh, -bound, bound);
    gv = clamp(gv, -bound, bound);
    // Colour edges below the threshold are texture, not form (the thesis: edge effects are
    // "prone to noise, especially when using photorealistic textures"): they are removed
    // and the rest rescaled, so that depth edges and strong colour edges keep their weight.
    let color_sq = dot(gh.rgb, gh.rgb) + dot(gv.rgb, gv.rgb);
    let depth_sq = gh.a * gh.a + gv.a * gv.a;
    let threshold = clamp(params.color_threshold, 0.0, 0.95);
    let color_edge = max(sqrt(color_sq) - threshold, 0.0) / (1.0 - threshold);
    let e = min(sqrt(color_edge * color_edge + depth_sq), 1.0);
    return Outputs(e, vec4<f32>(e, e, e, 0.0));
}
