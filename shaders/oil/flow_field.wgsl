#import atelier::sampling::load_uv

struct Params {
    relax: f32,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var tensor: texture_2d<f32>;
@group(0) @binding(2) var coarse: texture_2d<f32>;

@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> {
    // Bounded so that a huge tensor cannot overflow the squares below.
    // Relaxation: a widely smoothed tensor is added to the local one, so that where the local
    // orientation is weak (flat colour, fine texture) the flow follows the larger form instead
    // of wandering, while strong local structure still dominates.
    let relax = clamp(params.relax, 0.0, 100.0);
    let t = clamp(
        load_uv(tensor, uv) + relax * load_uv(coarse, uv),
        vec4<f32>(-1e6),
        vec4<f32>(1e6),
    );
    let e = t.x;
    let f = t.y;
    let g = t.z;
    let root = sqrt(max((e - g) * (e - g) + 4.0 * f * f, 0.0));
    let l1 = 0.5 * (e + g + root);
    let l2 = 0.5 * (e + g - root);
    // Of the two equivalent forms of the minor eigenvector take the one whose large component
    // does not cancel: (-F, l1 - G) when E >= G, (l1 - E, -F) otherwise.
    var dir = select(vec2<f32>(l1 - e, -f), vec2<f32>(-f, l1 - g), e >= g);
    let len = length(dir);
    if (len > 1e-12) {
        dir = dir / len;
    } else {
        dir = vec2<f32>(0.0, 1.0);
    }
    let sum = l1 + l2;
    var anisotropy = 0.0;
    if (sum > 1e-12) {
        anisotropy = clamp((l1 - l2) / sum, 0.0, 1.0);
    }
    return vec4<f32>(dir, anisotropy, l1);
}
