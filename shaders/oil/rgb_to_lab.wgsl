#import atelier::sampling::load_uv

@group(0) @binding(0) var color: texture_2d<f32>;

fn lab_f(t: f32) -> f32 {
    if (t > 0.008856) {
        return pow(t, 1.0 / 3.0);
    }
    return 7.787 * t + 16.0 / 116.0;
}

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    let c = load_uv(color, uv);
    // Linear sRGB primaries to XYZ (D65), scaled to the white point (95.047, 100, 108.883).
    let rgb = clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(4.0));
    let x = dot(rgb, vec3<f32>(0.4124, 0.3576, 0.1805)) / 0.95047;
    let y = dot(rgb, vec3<f32>(0.2126, 0.7152, 0.0722));
    let z = dot(rgb, vec3<f32>(0.0193, 0.1192, 0.9505)) / 1.08883;
    let fx = lab_f(x);
    let fy = lab_f(y);
    let fz = lab_f(z);
    let l = 116.0 * fy - 16.0;
    let a = 500.0 * (fx - fy);
    let b = 200.0 * (fy - fz);
    return vec4<f32>(l / 100.0, 0.5 + a / 254.0, 0.5 + b / 254.0, c.a);
}
