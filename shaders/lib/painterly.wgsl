#define_import_path atelier::painterly

// The painterly reflectance of thesis chapter 4 (eqs. 4.1-4.8). Wrap parameters are divided
// by; below this they are taken as zero, the limit of each area as its wrap goes to zero, so
// no value in the UI range or beyond yields NaN or Inf.
const WRAP_EPSILON: f32 = 1e-4;

// Eqs. 4.5 / 4.6: the lit-side area covered by a cangiante or dilute wrap, in [0, 1].
fn lit_area(ndotl: f32, wrap: f32) -> f32 {
    if (wrap <= WRAP_EPSILON) {
        return 0.0;
    }
    return clamp(((wrap - 1.0) + ndotl) / wrap, 0.0, 1.0);
}

// Eq. 4.3: the shade area S_A on the dark side, in [0, 1].
fn shade_area(ndotl: f32, wrap: f32) -> f32 {
    if (wrap <= WRAP_EPSILON) {
        return 0.0;
    }
    return clamp(((wrap - 1.0) - ndotl) / wrap, 0.0, 1.0);
}

// Eq. 4.1, with the saturated light term of MNPR's material in place of the raw N.L:
// D = d_f (L - 1) + 1.
fn diffuse_control(light: vec3<f32>, diffuse_factor: f32) -> vec3<f32> {
    return diffuse_factor * (light - 1.0) + 1.0;
}

// Eq. 4.7: C_c = C + C_A c.
fn cangiante(color: vec3<f32>, area: f32, amount: f32) -> vec3<f32> {
    return color + area * amount;
}

// Eq. 4.8: C_d = d D_A (C_p - C_c) + C_c.
fn dilute(color: vec3<f32>, paper: vec3<f32>, area: f32, amount: f32) -> vec3<f32> {
    return amount * area * (paper - color) + color;
}

// Eq. 4.2: C_Do = D (C - C_s) + C_s.
fn shade_override(color: vec3<f32>, shade: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    return d * (color - shade) + shade;
}

// Eq. 4.4: C_o = S_A (C_s - C_D) + C_D.
fn shade_wrap(diffuse_color: vec3<f32>, shade: vec3<f32>, area: f32) -> vec3<f32> {
    return area * (shade - diffuse_color) + diffuse_color;
}

// Highlights stay finite in 16-bit targets whatever the roll-off.
const MAX_HIGHLIGHT: f32 = 64.0;

// Blinn isotropic highlight; the roll-off sets its size (exponent 2 / roll_off^2).
fn blinn(n: vec3<f32>, h: vec3<f32>, roll_off: f32) -> f32 {
    let r = max(roll_off, 0.01);
    return pow(max(dot(n, h), 0.0), 2.0 / (r * r));
}

// Ward anisotropic highlight with roll-offs along the tangent and the bitangent.
fn ward(n: vec3<f32>, h: vec3<f32>, l: vec3<f32>, v: vec3<f32>, t: vec3<f32>, b: vec3<f32>, au: f32, av: f32) -> f32 {
    let nl = dot(n, l);
    let nv = dot(n, v);
    let nh = dot(n, h);
    if (nl <= 0.0 || nv <= 0.0 || nh <= 1e-4) {
        return 0.0;
    }
    let x = max(au, 1e-3);
    let y = max(av, 1e-3);
    let ht = dot(h, t) / x;
    let hb = dot(h, b) / y;
    let e = -(ht * ht + hb * hb) / (nh * nh);
    return min(exp(e) / (4.0 * 3.14159265 * x * y * sqrt(max(nl * nv, 1e-8))), MAX_HIGHLIGHT);
}

// The highlight's transition: diffusion 0 is a hard edge, 1 the model's own falloff.
fn diffuse_highlight(s: f32, diffusion: f32) -> f32 {
    return mix(step(0.5, s), s, clamp(diffusion, 0.0, 1.0));
}
