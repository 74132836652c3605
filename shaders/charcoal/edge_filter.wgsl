#import atelier::sampling::load_uv

struct Params {
    contour: f32,
    contour_threshold: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var blurred: texture_2d<f32>;
@group(0) @binding(3) var softening: texture_2d<f32>;
@group(0) @binding(4) var edges: texture_2d<f32>;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let t = clamp(3.0 * load_uv(softening, uv).r, 0.0, 1.0);
    let c = mix(load_uv(color, uv), load_uv(blurred, uv), t);
    // Contour lines: charcoal pressed along silhouettes and creases (the RGBD edges), faded
    // in over a band above the threshold so that faint texture edges draw nothing. Softened
    // edges (t) are rubbed out, so the softening control also lifts the line.
    let lo = clamp(params.contour_threshold, 0.0, 0.99);
    let e = clamp(load_uv(edges, uv).r, 0.0, 1.0);
    let line = clamp(params.contour, 0.0, 1.0) * smoothstep(lo, min(2.0 * lo + 0.1, 1.0), e) * (1.0 - t);
    return vec4<f32>(c.rgb * (1.0 - line), c.a);
}
