#define_import_path atelier::sampling

// Texel fetch with coordinates clamped to the edge (MNPR's point/clamp sampling).
fn load_clamped(t: texture_2d<f32>, p: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(t));
    return textureLoad(t, clamp(p, vec2<i32>(0), size - vec2<i32>(1)), 0);
}

// Bilinear read at a normalised coordinate, for any float format (including the
// non-filterable 32-bit ones) and any resolution of the input relative to the target.
fn sample_bilinear(t: texture_2d<f32>, uv: vec2<f32>) -> vec4<f32> {
    let size = vec2<f32>(textureDimensions(t));
    let p = uv * size - 0.5;
    let base = floor(p);
    let f = p - base;
    let i = vec2<i32>(base);
    let a = load_clamped(t, i);
    let b = load_clamped(t, i + vec2<i32>(1, 0));
    let c = load_clamped(t, i + vec2<i32>(0, 1));
    let d = load_clamped(t, i + vec2<i32>(1, 1));
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// Nearest texel at a normalised coordinate, for inputs of any resolution (MNPR's point/clamp
// sampling; tiers may run a node's inputs at another size than its target).
fn load_uv(t: texture_2d<f32>, uv: vec2<f32>) -> vec4<f32> {
    let size = vec2<f32>(textureDimensions(t));
    return load_clamped(t, vec2<i32>(floor(uv * size)));
}

// Nearest texel with mirrored addressing (MNPR's point/mirror sampler of substrate
// distortion): coordinates past an edge reflect back into the image.
fn load_mirrored(t: texture_2d<f32>, uv: vec2<f32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(t));
    let p = vec2<i32>(floor(uv * vec2<f32>(size)));
    let period = 2 * size;
    let m = ((p % period) + period) % period;
    let q = select(m, period - vec2<i32>(1) - m, m >= size);
    return textureLoad(t, clamp(q, vec2<i32>(0), size - vec2<i32>(1)), 0);
}

// Texel fetch with wrapped (repeating) coordinates: tiling textures such as paper.
fn load_wrapped(t: texture_2d<f32>, p: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(t));
    return textureLoad(t, ((p % size) + size) % size, 0);
}

// Bilinear read of a tiling texture at a position in its own texels (texel centres at +0.5).
fn sample_wrapped(t: texture_2d<f32>, texel_pos: vec2<f32>) -> vec4<f32> {
    let p = texel_pos - 0.5;
    let base = floor(p);
    let f = p - base;
    let i = vec2<i32>(base);
    let a = load_wrapped(t, i);
    let b = load_wrapped(t, i + vec2<i32>(1, 0));
    let c = load_wrapped(t, i + vec2<i32>(0, 1));
    let d = load_wrapped(t, i + vec2<i32>(1, 1));
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}
