#import atelier::sampling::{load_uv, load_mirrored}
#import atelier::frame::frame

struct Params {
    distortion: f32,
    at_edges: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var depth: texture_2d<f32>;
@group(0) @binding(3) var substrate: texture_2d<f32>;
@group(0) @binding(4) var substrate_ctrl: texture_2d<f32>;
@group(0) @binding(5) var edges: texture_2d<f32>;

// A destination nearer by more than this (normalized depth) is in front.
const DEPTH_TOLERANCE: f32 = 0.01;

// The shift in uv at a pixel for a given control value: paper normal times the amount, in
// pixels of the render (MNPR: distortion x 5 x saturate(control + 0.2)).
fn shift(normal: vec2<f32>, control: f32) -> vec2<f32> {
    let amount = clamp(params.distortion, -1e3, 1e3) * 5.0 * clamp(control + 0.2, 0.0, 1.0);
    return normal * amount * frame.scale * frame.texel;
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let normal = clamp(load_uv(substrate, uv).rg * 2.0 - 1.0, vec2<f32>(-4.0), vec2<f32>(4.0));
    var offset = shift(normal, load_uv(substrate_ctrl, uv).r);
    if (params.at_edges != 0u) {
        let e = clamp(load_uv(edges, uv).r, 0.0, 1.0);
        return mix(load_uv(color, uv), load_mirrored(color, uv + offset), e);
    }
    let here = load_uv(depth, uv).r;
    let dest = uv + offset;
    if (here - load_uv(depth, dest).r > DEPTH_TOLERANCE) {
        // The destination is in front: use its distortion amount instead.
        offset = shift(normal, load_uv(substrate_ctrl, dest).r);
        if (here - load_uv(depth, uv + offset).r > DEPTH_TOLERANCE) {
            offset = vec2<f32>(0.0);
        }
    }
    return load_mirrored(color, uv + offset);
}
