// The editor's viewer (thesis 6.3.1, operation breakdown): draws any render target into an
// 8-bit sRGB display texture that egui shows, with channel isolation, a colour-space switch,
// inversion of negative values and an exposure gain. Targets are read with textureLoad, so
// every target format (f16, f32, one or four channels) works without a filtering sampler.

struct View {
    // 0: RGB, 1: R, 2: G, 3: B, 4: A.
    channel: u32,
    // 1: the target holds linear colour and is shown through the sRGB transfer (what a
    // render looks like); 0: values are shown as display intensities (data, masks).
    srgb: u32,
    // 1: show -value, so negative parts of signed control maps become visible.
    invert: u32,
    // Channels the target has (1 or 4): one-channel targets show grey.
    channels: u32,
    // Size of the display texture in pixels.
    display: vec2<f32>,
    gain: f32,
    // 0: values; 1: flow field as an orientation wheel; 2: structure tensor as one.
    mode: u32,
    // The part of the source shown (texture coordinates: min, size): the 2D zoom.
    window: vec4<f32>,
};

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var<uniform> view: View;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv * vec2<f32>(2.0, -2.0) + vec2<f32>(-1.0, 1.0), 0.0, 1.0);
}

// The mean of the source texels under a display pixel (a box filter), so small thumbnails
// of large targets do not alias; at 1:1 it is one texel.
fn source_value(position: vec2<f32>, display: vec2<f32>) -> vec4<f32> {
    let size = vec2<f32>(textureDimensions(source));
    let scale = size * view.window.zw / display;
    let lo = view.window.xy * size + (position - 0.5) * scale;
    let taps = clamp(vec2<i32>(ceil(scale)), vec2<i32>(1), vec2<i32>(4));
    let step = scale / vec2<f32>(taps);
    let max_texel = vec2<i32>(size) - 1;
    var sum = vec4<f32>(0.0);
    for (var j = 0; j < taps.y; j++) {
        for (var i = 0; i < taps.x; i++) {
            let p = lo + (vec2<f32>(f32(i), f32(j)) + 0.5) * step;
            sum += textureLoad(source, clamp(vec2<i32>(floor(p)), vec2<i32>(0), max_texel), 0);
        }
    }
    return sum / f32(taps.x * taps.y);
}

fn linear_from_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// Hue (turns), saturation and value to display RGB.
fn hsv(h: f32, s: f32, v: f32) -> vec3<f32> {
    let k = fract(vec3<f32>(h) + vec3<f32>(0.0, 2.0 / 3.0, 1.0 / 3.0)) * 6.0;
    let rgb = clamp(abs(k - 3.0) - 1.0, vec3<f32>(0.0), vec3<f32>(1.0));
    return v * mix(vec3<f32>(1.0), rgb, s);
}

// An orientation (radians, of period pi) as a hue: opposite directions get the same colour.
fn orientation_hue(angle: f32) -> f32 {
    return fract(angle / 3.14159265 + 1.0);
}

// Flow (xy: direction of arbitrary sign, z: anisotropy) and structure tensors (E, F, G) as
// orientation colour wheels, in display values.
fn wheel(v: vec4<f32>) -> vec3<f32> {
    if (view.mode == 1u) {
        let len = length(v.xy);
        if (!(len > 1e-12)) {
            return vec3<f32>(0.0);
        }
        return hsv(orientation_hue(atan2(v.y, v.x)), clamp(v.z, 0.0, 1.0), 1.0);
    }
    let e = v.x;
    let f = v.y;
    let g = v.z;
    let root = sqrt(max((e - g) * (e - g) + 4.0 * f * f, 0.0));
    let major = max(0.5 * (e + g + root), 0.0);
    let minor = max(0.5 * (e + g - root), 0.0);
    let anisotropy = select(0.0, (major - minor) / (major + minor), major + minor > 1e-20);
    // The major eigenvector's angle; the flow runs across it.
    let angle = 0.5 * atan2(2.0 * f, e - g);
    // Brightness on a log scale, 14 stops below white (the exposure sets white): structure
    // of any strength shows, weak structure dimmer, flat areas black.
    let brightness = clamp((log2(max(major * view.gain, 1e-30)) + 14.0) / 14.0, 0.0, 1.0);
    return hsv(orientation_hue(angle), anisotropy, brightness);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    var v = source_value(position.xy, view.display);
    if (view.mode != 0u && view.channels == 4u) {
        let shown = wheel(v);
        let broken = any(shown != shown) || any(v != v);
        // The display texture encodes to sRGB on write: the wheel's values are display ones.
        return vec4<f32>(select(linear_from_srgb(shown), vec3<f32>(1.0, 0.0, 1.0), broken), 1.0);
    }
    if (view.channels == 1u) {
        v = vec4<f32>(v.rrr, 1.0);
    }
    if (view.invert == 1u) {
        v = vec4<f32>(-v.rgb, -v.a);
    }
    var rgb = v.rgb;
    switch view.channel {
        case 1u: { rgb = v.rrr; }
        case 2u: { rgb = v.ggg; }
        case 3u: { rgb = v.bbb; }
        case 4u: { rgb = select(v.aaa, vec3<f32>(1.0), view.channels == 1u); }
        default: {}
    }
    // NaN and Inf are shown magenta: a filter that blew up is visible at once.
    let bad = any(rgb != rgb) || any(abs(rgb) > vec3<f32>(3.0e38));
    rgb = clamp(rgb * view.gain, vec3<f32>(0.0), vec3<f32>(1.0));
    if (view.srgb == 0u) {
        // The display texture encodes to sRGB on write; pre-decode so the stored value is
        // the raw one.
        rgb = linear_from_srgb(rgb);
    }
    if (bad) {
        rgb = vec3<f32>(1.0, 0.0, 1.0);
    }
    return vec4<f32>(rgb, 1.0);
}
