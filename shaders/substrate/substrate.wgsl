#import atelier::sampling::sample_wrapped
#import atelier::frame::frame

struct Params {
    encoding: u32,
    scale: f32,
    roughness: f32,
    relief: f32,
    offset: vec2<f32>,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var paper: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(paper));
    var s = vec3<f32>(0.5);
    if (size.x > 1.0 || size.y > 1.0) {
        // Position in paper texels: one per render pixel at scale 1, whatever the tier.
        let render_px = pos.xy / max(frame.scale, 1e-6);
        let offset = clamp(params.offset, vec2<f32>(-1e4), vec2<f32>(1e4));
        let p = render_px / max(params.scale, 0.01) + fract(offset) * size;
        let here = sample_wrapped(paper, p);
        if (params.encoding == 1u) {
            s = here.rgb;
        } else {
            let dx = sample_wrapped(paper, p + vec2<f32>(1.0, 0.0)).r - sample_wrapped(paper, p - vec2<f32>(1.0, 0.0)).r;
            let dy = sample_wrapped(paper, p + vec2<f32>(0.0, 1.0)).r - sample_wrapped(paper, p - vec2<f32>(0.0, 1.0)).r;
            // MNPR's layout: U follows -dH/dx, V follows +dH/dy (rows downward).
            s = vec3<f32>(0.5 - 0.5 * params.relief * dx, 0.5 + 0.5 * params.relief * dy, here.r);
        }
    }
    // Eq. 5.2 on height and inclinations alike.
    return vec4<f32>((s - 0.5) * params.roughness + 0.5, 0.0);
}
