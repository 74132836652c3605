#import atelier::sampling::load_uv
#import atelier::frame::frame

struct Params {
    reach: f32,
    extent: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var abstraction_ctrl: texture_2d<f32>;
@group(0) @binding(2) var depth: texture_2d<f32>;
@group(0) @binding(3) var horizontal: texture_2d<f32>;

// MNPR always takes 81 taps; the radius only sets sigma. At the default reach (sigma 15 px)
// 40 taps each way reach 2.7 sigma: `extent` (the `reference` tier) reaches further.
const TAPS: i32 = 40;
const MAX_TAPS: i32 = 160;

// (mixing, smudging) as a pass reads them: abstraction (b, r), or the horizontal result (r, g).
fn controls(t: texture_2d<f32>, uv: vec2<f32>, from_abstraction: bool) -> vec2<f32> {
    let a = load_uv(t, uv);
    return select(a.rg, vec2<f32>(a.b, a.r), from_abstraction);
}

fn spread(src: texture_2d<f32>, from_abstraction: bool, uv: vec2<f32>, dir: vec2<f32>) -> vec4<f32> {
    let own = controls(src, uv, from_abstraction);
    let c = own.x;
    // sigma = radius / 2 with radius (1 + c) reach, at least half a pixel (MNPR hazard 12:
    // a control of -1 gave sigma 0).
    let sigma = max(0.5 * (1.0 + clamp(c, -1.0, 4.0)) * params.reach * frame.scale, 0.5);
    let here = load_uv(depth, uv).r;
    var sum = vec2<f32>(0.0);
    var total = 0.0;
    var taps = TAPS;
    if (params.extent > 0.0) {
        taps = clamp(i32(ceil(params.extent * sigma)), TAPS, MAX_TAPS);
    }
    for (var k = -taps; k <= taps; k = k + 1) {
        let p = clamp(uv + f32(k) * dir, vec2<f32>(0.0), vec2<f32>(1.0));
        let other = controls(src, p, from_abstraction);
        let front = here > load_uv(depth, p).r;
        // Decided per tap (MNPR's flag stays set for all later taps once one tap blends,
        // which makes the result depend on the loop order).
        let blend = (other.x != 0.0 && front) || (c != 0.0 && !front);
        let x = f32(k);
        let w = exp(-0.5 * x * x / (sigma * sigma));
        sum = sum + w * select(own, other, blend);
        total = total + w;
    }
    return vec4<f32>(sum / total, 0.0, 0.0);
}

@fragment
fn fs_horizontal(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return spread(abstraction_ctrl, true, uv, vec2<f32>(frame.texel.x, 0.0));
}

@fragment
fn fs_vertical(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    return spread(horizontal, false, uv, vec2<f32>(0.0, frame.texel.y));
}
