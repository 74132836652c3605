#import atelier::sampling::load_uv
#import atelier::relief::{relief_normal, light_from}

struct Params {
    shading: f32,
    light_direction: f32,
    light_tilt: f32,
    opaque: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var substrate: texture_2d<f32>;


@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let s = clamp(load_uv(substrate, uv).rg, vec2<f32>(-4.0), vec2<f32>(5.0));
    let n = relief_normal(s);
    // Eq. 5.6; faces turned away from the light get no negative light (MNPR hazard 9).
    let lit = 1.0 - clamp(params.shading, 0.0, 1.0) * (1.0 - max(dot(light_from(params.light_direction, params.light_tilt), n), 0.0));
    return vec4<f32>(c.rgb * lit, select(c.a, 1.0, params.opaque != 0u));
}
