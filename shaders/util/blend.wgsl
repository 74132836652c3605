#import atelier::sampling::sample_bilinear

struct Params {
    mode: u32,
    factor: f32,
    use_mask: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var base: texture_2d<f32>;
@group(0) @binding(2) var layer: texture_2d<f32>;
@group(0) @binding(3) var mask: texture_2d<f32>;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let a = sample_bilinear(base, uv);
    let b = sample_bilinear(layer, uv);
    var combined: vec3<f32>;
    switch params.mode {
        case 1u: { combined = a.rgb * b.rgb; }
        case 2u: { combined = 1.0 - (1.0 - a.rgb) * (1.0 - b.rgb); }
        case 3u: { combined = a.rgb + b.rgb; }
        default: { combined = b.rgb; }
    }
    var t = params.factor;
    if (params.use_mask != 0u) {
        t = t * sample_bilinear(mask, uv).r;
    }
    return vec4<f32>(mix(a.rgb, combined, t), a.a);
}
