#import atelier::sampling::load_uv
#import atelier::relief::{relief_normal, light_from}

struct Params {
    shading: f32,
    light_direction: f32,
    light_tilt: f32,
    specular: f32,
    shininess: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var substrate: texture_2d<f32>;


fn overlay(base: vec3<f32>, light: f32) -> vec3<f32> {
    let b = clamp(base, vec3<f32>(0.0), vec3<f32>(1.0));
    let l = clamp(light, 0.0, 1.0);
    let low = 2.0 * b * l;
    let high = 1.0 - 2.0 * (1.0 - b) * (1.0 - l);
    return select(high, low, b < vec3<f32>(0.5));
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    let s = clamp(load_uv(substrate, uv).rg, vec2<f32>(-4.0), vec2<f32>(5.0));
    let n = relief_normal(s);
    let l = light_from(params.light_direction, params.light_tilt);
    let diffuse = max(dot(n, l), 0.0);
    // The strokes' relief light is taken relative to flat paint, so that flat paint keeps its
    // colour (overlay with 0.5 is the identity) and only the relief lights and shades it.
    let relief = clamp(0.5 + (diffuse - max(l.z, 0.0)), 0.0, 1.0);
    // Varnish highlight: a lobe about the light direction (MNPR's (N.L)^16), which flat
    // paint under a tilted light does not reach.
    let highlight = clamp(params.specular, 0.0, 10.0)
        * pow(diffuse, clamp(params.shininess, 1.0, 1024.0));
    let shading = clamp(params.shading, 0.0, 1.0);
    let canvas = c.rgb * (1.0 - shading * (1.0 - diffuse));
    let lit = mix(c.rgb, overlay(c.rgb, relief), 2.0 * shading) + highlight;
    let paint = clamp(c.a, 0.0, 1.0);
    return vec4<f32>(mix(canvas, lit, paint), 1.0);
}
