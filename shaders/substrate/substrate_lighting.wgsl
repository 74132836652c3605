#import atelier::sampling::load_uv

struct Params {
    shading: f32,
    light_direction: f32,
    light_tilt: f32,
    opaque: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var substrate: texture_2d<f32>;

const DEG: f32 = 0.017453292;

// The paper normal in image space (x right, y down, z towards the viewer) from MNPR's
// 0.5-centred inclinations.
fn paper_normal(s: vec2<f32>) -> vec3<f32> {
    return normalize(vec3<f32>(2.0 * (s.x - 0.5), -2.0 * (s.y - 0.5), 1.0));
}

fn light_vector() -> vec3<f32> {
    let dir = params.light_direction * DEG;
    let tilt = clamp(params.light_tilt, -90.0, 90.0) * DEG;
    return vec3<f32>(sin(dir) * cos(tilt), cos(dir) * cos(tilt), sin(tilt));
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let s = clamp(load_uv(substrate, uv).rg, vec2<f32>(-4.0), vec2<f32>(5.0));
    let n = paper_normal(s);
    // Eq. 5.6; faces turned away from the light get no negative light (MNPR hazard 9).
    let lit = 1.0 - clamp(params.shading, 0.0, 1.0) * (1.0 - max(dot(light_vector(), n), 0.0));
    return vec4<f32>(c.rgb * lit, select(c.a, 1.0, params.opaque != 0u));
}
