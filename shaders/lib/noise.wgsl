#define_import_path atelier::noise

// 3D simplex noise (Perlin 2001, in the formulation of Gustavson and McEwan 2012: a
// permutation polynomial instead of lookup tables, gradients on an octahedron). Output in
// about [-1, 1]; finite for every finite input.

fn mod289_3(x: vec3<f32>) -> vec3<f32> {
    return x - floor(x * (1.0 / 289.0)) * 289.0;
}

fn mod289_4(x: vec4<f32>) -> vec4<f32> {
    return x - floor(x * (1.0 / 289.0)) * 289.0;
}

fn permute(x: vec4<f32>) -> vec4<f32> {
    return mod289_4(((x * 34.0) + 10.0) * x);
}

fn simplex3(position: vec3<f32>) -> f32 {
    // Far from the origin f32 loses the lattice; wrap into a range where it keeps it.
    let v = position - floor(position * (1.0 / 2890.0)) * 2890.0;
    let c = vec2<f32>(1.0 / 6.0, 1.0 / 3.0);
    // The simplex cell and the offsets to its four corners.
    var i = floor(v + dot(v, vec3<f32>(c.y)));
    let x0 = v - i + dot(i, vec3<f32>(c.x));
    let g = step(x0.yzx, x0.xyz);
    let l = 1.0 - g;
    let i1 = min(g.xyz, l.zxy);
    let i2 = max(g.xyz, l.zxy);
    let x1 = x0 - i1 + c.x;
    let x2 = x0 - i2 + c.y;
    let x3 = x0 - 0.5;
    i = mod289_3(i);
    let p = permute(
        permute(permute(i.z + vec4<f32>(0.0, i1.z, i2.z, 1.0)) + i.y + vec4<f32>(0.0, i1.y, i2.y, 1.0))
            + i.x + vec4<f32>(0.0, i1.x, i2.x, 1.0),
    );
    // Gradients: 7×7 points over a square mapped onto an octahedron.
    let ns = vec3<f32>(2.0 / 7.0, 0.5 / 7.0 - 1.0, 1.0 / 7.0);
    let j = p - 49.0 * floor(p * ns.z * ns.z);
    let gx = floor(j * ns.z);
    let gy = floor(j - 7.0 * gx);
    let x = gx * ns.x + ns.y;
    let y = gy * ns.x + ns.y;
    let h = 1.0 - abs(x) - abs(y);
    let b0 = vec4<f32>(x.xy, y.xy);
    let b1 = vec4<f32>(x.zw, y.zw);
    let s0 = floor(b0) * 2.0 + 1.0;
    let s1 = floor(b1) * 2.0 + 1.0;
    let sh = -step(h, vec4<f32>(0.0));
    let a0 = b0.xzyw + s0.xzyw * sh.xxyy;
    let a1 = b1.xzyw + s1.xzyw * sh.zzww;
    let g0 = normalize(vec3<f32>(a0.xy, h.x));
    let g1 = normalize(vec3<f32>(a0.zw, h.y));
    let g2 = normalize(vec3<f32>(a1.xy, h.z));
    let g3 = normalize(vec3<f32>(a1.zw, h.w));
    // Radial falloff of each corner's contribution.
    var m = max(0.5 - vec4<f32>(dot(x0, x0), dot(x1, x1), dot(x2, x2), dot(x3, x3)), vec4<f32>(0.0));
    m = m * m;
    return 105.0 * dot(m * m, vec4<f32>(dot(g0, x0), dot(g1, x1), dot(g2, x2), dot(g3, x3)));
}
