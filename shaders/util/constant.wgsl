struct Params {
    value: vec4<f32>,
};

@group(0) @binding(0) var<uniform> params: Params;

struct Outputs {
    @location(0) color: vec4<f32>,
    @location(1) depth: f32,
    @location(2) control: vec4<f32>,
    @location(3) mask: f32,
    @location(4) vector: vec4<f32>,
    @location(5) tensor: vec4<f32>,
    @location(6) substrate: vec4<f32>,
    @location(7) edges: vec4<f32>,
};

@fragment
fn fs_main() -> Outputs {
    let v = params.value;
    return Outputs(v, v.x, v, v.x, v, v, v, v);
}
