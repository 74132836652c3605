#import atelier::sampling::load_uv

@group(0) @binding(0) var color: texture_2d<f32>;
@group(0) @binding(1) var blurred: texture_2d<f32>;
@group(0) @binding(2) var softening: texture_2d<f32>;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let t = clamp(3.0 * load_uv(softening, uv).r, 0.0, 1.0);
    return mix(load_uv(color, uv), load_uv(blurred, uv), t);
}
