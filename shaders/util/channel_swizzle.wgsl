#import atelier::sampling::sample_bilinear

struct Params {
    red: u32,
    green: u32,
    blue: u32,
    alpha: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;

fn pick(c: vec4<f32>, which: u32) -> f32 {
    switch which {
        case 0u: { return c.r; }
        case 1u: { return c.g; }
        case 2u: { return c.b; }
        case 3u: { return c.a; }
        case 4u: { return 0.0; }
        default: { return 1.0; }
    }
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = sample_bilinear(color, uv);
    return vec4<f32>(pick(c, params.red), pick(c, params.green), pick(c, params.blue), pick(c, params.alpha));
}
