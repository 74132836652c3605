#import atelier::color::luma
#import atelier::sampling::load_uv

struct Params {
    depth_range: vec2<f32>,
    saturation: f32,
    contrast: f32,
    brightness: f32,
    substrate_color: vec4<f32>,
    atmosphere_tint: vec4<f32>,
    atmosphere_range: vec2<f32>,
    // auto (0) or absolute (1): the compiler has already written the range in use above.
    depth_range_mode: u32,
    atmosphere_range_mode: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var specular: texture_2d<f32>;
@group(0) @binding(3) var depth: texture_2d<f32>;

struct Outputs {
    @location(0) color: vec4<f32>,
    @location(1) depth: f32,
};

// (x - lo) / (hi - lo) with an empty range taken as a step at lo instead of 0 / 0.
fn remap(x: f32, range: vec2<f32>) -> f32 {
    let span = range.y - range.x;
    if (abs(span) < 1e-6) {
        return select(0.0, 1.0, x >= range.x);
    }
    return (x - range.x) / span;
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> Outputs {
    let lit = load_uv(color, uv);
    let spec = load_uv(specular, uv);
    let mask = clamp(spec.a, 0.0, 1.0);
    let distance = load_uv(depth, uv).r;

    // The scene pass has already multiplied the diffuse factor in (the painterly material
    // needs it for shade override and wrap, eqs. 4.2-4.4); what remains is the highlight.
    var c = lit.rgb + spec.rgb * mask;
    let grey = luma(c);
    c = mix(vec3<f32>(grey), c, params.saturation);
    c = mix(vec3<f32>(0.5), c, params.contrast * 0.5 + 0.5);
    c = clamp(c + params.brightness - 1.0, vec3<f32>(0.0), vec3<f32>(1.0));
    let fog = clamp(remap(distance, params.atmosphere_range), 0.0, 1.0);
    c = mix(c, params.atmosphere_tint.rgb, fog);

    var out: Outputs;
    out.color = vec4<f32>(mix(params.substrate_color.rgb, c, mask), mask);
    // Background (mask 0) sits at depth 1, the end of the range.
    out.depth = select(1.0, remap(distance, params.depth_range), mask > 0.0);
    return out;
}
