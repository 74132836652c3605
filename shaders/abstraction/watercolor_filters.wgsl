#import atelier::sampling::load_uv
#import atelier::frame::frame

struct Params {
    bleeding_radius: i32,
    bleeding_threshold: f32,
    edge_darkening_width: i32,
    gaps_overlaps_width: i32,
    full_2d: u32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var color: texture_2d<f32>;
@group(0) @binding(2) var edges: texture_2d<f32>;
@group(0) @binding(3) var depth: texture_2d<f32>;
@group(0) @binding(4) var edge_ctrl: texture_2d<f32>;
@group(0) @binding(5) var abstraction_ctrl: texture_2d<f32>;
@group(0) @binding(6) var bleeding_h: texture_2d<f32>;
@group(0) @binding(7) var edges_h: texture_2d<f32>;

// Loop caps (MNPR's [unroll] limits): bleeding radius 80 (161 weights), edge-darkening
// radius 100, gaps & overlaps width 10 (20 at double scale).
const MAX_BLEED_RADIUS: i32 = 80;
const MAX_DARKEN_RADIUS: i32 = 100;
const MAX_GAPS_WIDTH: i32 = 20;

struct Outputs {
    @location(0) bleeding: vec4<f32>,
    @location(1) edges: vec4<f32>,
};

// Radii are given in pixels of the render; a tier that scales the node scales them too.
fn scaled(px: i32) -> f32 {
    return f32(px) * frame.scale;
}

fn bleed_radius() -> i32 {
    return clamp(i32(scaled(params.bleeding_radius)), 1, MAX_BLEED_RADIUS);
}

// Algorithm 2 for one tap: what a source pixel (colour `s`, control in s.a, depth `sd`)
// takes from a neighbour (`d`, `dd`) at kernel distance `reach` in [0, 1]. Bleeding pixels
// do not take colour from un-bled pixels in front of them; bleeding pixels in front bleed
// over the ones behind; at equal depth the source's own control decides.
fn bleed_tap(s: vec4<f32>, sd: f32, d: vec4<f32>, dd: f32, reach: f32) -> vec4<f32> {
    if (max(d.a, s.a) >= reach) {
        let source_behind = (sd - params.bleeding_threshold) > dd;
        let bleed = (d.a > 0.0 && source_behind) || (s.a > 0.0 && !source_behind);
        if (bleed) {
            return d;
        }
    }
    return s;
}

fn gauss(x: f32, sigma: f32) -> f32 {
    return exp(-0.5 * x * x / (sigma * sigma));
}

// One direction of the bleeding blur, reading colour from `colors` and the bleeding control
// from channel `channel` of `controls`.
fn bleed_1d(colors: texture_2d<f32>, controls: texture_2d<f32>, channel: i32, uv: vec2<f32>, dir: vec2<f32>) -> vec4<f32> {
    let r = bleed_radius();
    let sigma = 2.0 * f32(r);
    let s = bleed_source(colors, controls, channel, uv);
    // Most pixels have no bleeding control within reach: then every tap takes the pixel's own
    // colour and the blur is the identity. Scanning the controls alone first saves the colour
    // and depth fetches there (the centre tap is always the pixel itself and is skipped).
    var in_scope = false;
    for (var a = -r; a <= r; a = a + 1) {
        let p = clamp(uv + f32(a) * dir, vec2<f32>(0.0), vec2<f32>(1.0));
        if (a != 0 && max(load_uv(controls, p)[channel], s.a) >= abs(f32(a)) / f32(r)) {
            in_scope = true;
            break;
        }
    }
    if (!in_scope) {
        return s;
    }
    let sd = load_uv(depth, uv).r;
    var sum = vec4<f32>(0.0);
    var total = 0.0;
    for (var a = -r; a <= r; a = a + 1) {
        let w = gauss(f32(a), sigma);
        let p = clamp(uv + f32(a) * dir, vec2<f32>(0.0), vec2<f32>(1.0));
        let d = bleed_source(colors, controls, channel, p);
        let dd = load_uv(depth, p).r;
        sum = sum + w * bleed_tap(s, sd, d, dd, abs(f32(a)) / f32(r));
        total = total + w;
    }
    return sum / total;
}

// The full 2D kernel (reference tier): every tap of the square at once, reach by the larger
// axis distance as in the separable version.
fn bleed_2d(uv: vec2<f32>) -> vec4<f32> {
    let r = bleed_radius();
    let sigma = 2.0 * f32(r);
    let s = bleed_source(color, abstraction_ctrl, 2, uv);
    // As in the separable version: without a control in reach the blur is the identity.
    var in_scope = false;
    for (var b = -r; b <= r && !in_scope; b = b + 1) {
        for (var a = -r; a <= r; a = a + 1) {
            let p = clamp(uv + vec2<f32>(f32(a), f32(b)) * frame.texel, vec2<f32>(0.0), vec2<f32>(1.0));
            let reach = f32(max(abs(a), abs(b))) / f32(r);
            if ((a != 0 || b != 0) && max(load_uv(abstraction_ctrl, p).b, s.a) >= reach) {
                in_scope = true;
                break;
            }
        }
    }
    if (!in_scope) {
        return s;
    }
    let sd = load_uv(depth, uv).r;
    var sum = vec4<f32>(0.0);
    var total = 0.0;
    for (var b = -r; b <= r; b = b + 1) {
        for (var a = -r; a <= r; a = a + 1) {
            let w = gauss(f32(a), sigma) * gauss(f32(b), sigma);
            let p = clamp(uv + vec2<f32>(f32(a), f32(b)) * frame.texel, vec2<f32>(0.0), vec2<f32>(1.0));
            let d = bleed_source(color, abstraction_ctrl, 2, p);
            let dd = load_uv(depth, p).r;
            let reach = f32(max(abs(a), abs(b))) / f32(r);
            sum = sum + w * bleed_tap(s, sd, d, dd, reach);
            total = total + w;
        }
    }
    return sum / total;
}

// Colour and bleeding control as the bleeding reads them: the stylization and abstraction
// control b in the horizontal pass, the horizontal result (control in a) in the vertical one.
fn bleed_source(colors: texture_2d<f32>, controls: texture_2d<f32>, channel: i32, uv: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(load_uv(colors, uv).rgb, load_uv(controls, uv)[channel]);
}

// Edge value read by the gradients: the Sobel magnitude (horizontal, channel 0) or the
// horizontal gradients (vertical; channel 1 darkening, 2 gaps & overlaps).
fn edge_at(t: texture_2d<f32>, channel: i32, uv: vec2<f32>) -> f32 {
    return load_uv(t, clamp(uv, vec2<f32>(0.0), vec2<f32>(1.0)))[channel];
}

// Edge-darkening gradient: a Gaussian of the edges whose radius follows edge control g.
fn darkening_gradient(t: texture_2d<f32>, channel: i32, uv: vec2<f32>, dir: vec2<f32>) -> f32 {
    let k = max(round(scaled(params.edge_darkening_width)), 1.0);
    let width = load_uv(edge_ctrl, uv).g;
    let radius = clamp(i32(max(1.0, k * (1.0 + 3.0 * width))), 1, MAX_DARKEN_RADIUS);
    let sigma = f32(radius) * 0.5;
    var sum = edge_at(t, channel, uv);
    var total = 1.0;
    for (var o = 1; o < radius; o = o + 1) {
        let w = gauss(f32(o), sigma);
        sum = sum + w * (edge_at(t, channel, uv + f32(o) * dir) + edge_at(t, channel, uv - f32(o) * dir));
        total = total + 2.0 * w;
    }
    return sum / total;
}

fn gaps_width() -> i32 {
    return clamp(i32(round(scaled(params.gaps_overlaps_width))), 1, MAX_GAPS_WIDTH);
}

// Gaps & overlaps gradient: a triangle (linear) filter of the edges.
fn linear_gradient(t: texture_2d<f32>, channel: i32, uv: vec2<f32>, dir: vec2<f32>) -> f32 {
    let g = gaps_width();
    var sum = edge_at(t, channel, uv);
    var total = 1.0;
    for (var l = 1; l < g; l = l + 1) {
        let w = 1.0 - f32(l) / f32(g);
        sum = sum + w * (edge_at(t, channel, uv + f32(l) * dir) + edge_at(t, channel, uv - f32(l) * dir));
        total = total + 2.0 * w;
    }
    return sum / total;
}

@fragment
fn fs_horizontal(@location(0) uv: vec2<f32>) -> Outputs {
    let dir = vec2<f32>(frame.texel.x, 0.0);
    var out: Outputs;
    if (params.full_2d != 0u) {
        out.bleeding = bleed_2d(uv);
    } else {
        out.bleeding = bleed_1d(color, abstraction_ctrl, 2, uv, dir);
    }
    out.edges = vec4<f32>(load_uv(edges, uv).r, darkening_gradient(edges, 0, uv, dir), linear_gradient(edges, 0, uv, dir), 0.0);
    return out;
}

@fragment
fn fs_vertical(@location(0) uv: vec2<f32>) -> Outputs {
    let dir = vec2<f32>(0.0, frame.texel.y);
    var out: Outputs;
    if (params.full_2d != 0u) {
        out.bleeding = load_uv(bleeding_h, uv);
    } else {
        out.bleeding = bleed_1d(bleeding_h, bleeding_h, 3, uv, dir);
    }
    // Weak gradients are removed (b^(1/b)) and the result adapted to the kernel size.
    let lin = linear_gradient(edges_h, 2, uv, dir);
    var go = 0.0;
    if (lin > 1e-4) {
        go = pow(pow(min(lin, 1.0), 1.0 / lin), 2.0 / f32(gaps_width()));
    }
    out.edges = vec4<f32>(load_uv(edges_h, uv).r, darkening_gradient(edges_h, 1, uv, dir), go, out.bleeding.a);
    return out;
}
