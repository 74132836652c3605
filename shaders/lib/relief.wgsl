#define_import_path atelier::relief

// Lighting of a relief seen from above (paper, canvas, impasto): image space with x right,
// y down and z towards the viewer.

const DEG: f32 = 0.017453292;

// The surface normal from MNPR's 0.5-centred U, V inclinations.
fn relief_normal(s: vec2<f32>) -> vec3<f32> {
    return normalize(vec3<f32>(2.0 * (s.x - 0.5), -2.0 * (s.y - 0.5), 1.0));
}

// Unit direction towards a light at `direction` degrees in the image plane (180 is the top)
// and `tilt` degrees above the surface.
fn light_from(direction: f32, tilt: f32) -> vec3<f32> {
    let d = direction * DEG;
    let t = clamp(tilt, -90.0, 90.0) * DEG;
    return vec3<f32>(sin(d) * cos(t), cos(d) * cos(t), sin(t));
}
