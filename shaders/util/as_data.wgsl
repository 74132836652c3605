#import atelier::sampling::load_uv

@group(0) @binding(0) var color: texture_2d<f32>;

struct Outputs {
    @location(0) depth: f32,
    @location(1) control: vec4<f32>,
    @location(2) mask: f32,
    @location(3) vector: vec4<f32>,
    @location(4) substrate: vec4<f32>,
    @location(5) edges: vec4<f32>,
};

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> Outputs {
    let v = load_uv(color, uv);
    return Outputs(v.r, v, v.r, v, v, v);
}
