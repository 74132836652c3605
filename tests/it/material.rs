//! The painterly material (thesis eqs. 4.1–4.8) against an f64 CPU reference on a sphere
//! study, including the extremes of every wrap parameter; plain glTF files render; unknown
//! material keys are warnings.

use crate::common;

use atelier::graph::ParamValue;
use atelier::render::{RenderRequest, Renderer};
use serde_json::{Value, json};

const SIZE: u32 = 64;
const ALBEDO: [f64; 3] = [0.6, 0.3, 0.15];

/// Thesis eqs. 4.1–4.8 in f64, in the order the scene pass applies them (see
/// shaders/lib/painterly.wgsl): cangiante, dilution, diffuse control, shade.
fn reference(ndotl: f64, p: &Value) -> [f64; 3] {
    reference_with(ALBEDO, ndotl, p)
}

/// [`reference`] for a base colour C.
fn reference_with(albedo: [f64; 3], ndotl: f64, p: &Value) -> [f64; 3] {
    let get = |k: &str, d: f64| p.get(k).and_then(Value::as_f64).unwrap_or(d);
    let col = |k: &str, d: [f64; 3]| {
        p.get(k)
            .and_then(Value::as_array)
            .map(|a| {
                [
                    a[0].as_f64().unwrap(),
                    a[1].as_f64().unwrap(),
                    a[2].as_f64().unwrap(),
                ]
            })
            .unwrap_or(d)
    };
    let area = |num: f64, w: f64| {
        if w <= 1e-4 {
            0.0
        } else {
            (num / w).clamp(0.0, 1.0)
        }
    };
    let (df, sw, c, cw) = (
        get("diffuse_factor", 0.8),
        get("shade_wrap", 0.0),
        get("cangiante", 0.0),
        get("cangiante_wrap", 1.0),
    );
    let (d, dw) = (get("dilute", 0.0), get("dilute_wrap", 1.0));
    let shade = col("shade_color", [0.0; 3]);
    let paper = col("paper_color", [1.0; 3]);
    let over = p
        .get("shade_override")
        .and_then(Value::as_bool)
        .unwrap_or(false);
    let ca = area((cw - 1.0) + ndotl, cw); // 4.5
    let da = area((dw - 1.0) + ndotl, dw); // 4.6
    let sa = area((sw - 1.0) - ndotl, sw); // 4.3
    let light = ndotl.max(0.0); // key light of intensity 1, no ambient
    let big_d = df * (light - 1.0) + 1.0; // 4.1
    let mut out = [0.0; 3];
    for i in 0..3 {
        let cc = albedo[i] + ca * c; // 4.7
        let cdil = d * da * (paper[i] - cc) + cc; // 4.8
        out[i] = if over {
            big_d * (cdil - shade[i]) + shade[i] // 4.2
        } else {
            let cd = cdil * big_d;
            sa * (shade[i] - cd) + cd // 4.4
        };
    }
    out
}

/// Renders the sphere study with `extras`; returns (colour, normals, mask) read back.
fn render(
    renderer: &mut Renderer,
    dir: &std::path::Path,
    extras: &Value,
) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<String>) {
    render_lit(renderer, dir, extras, &[])
}

/// A light of the sphere study: (light JSON, node translation, node rotation quaternion).
type TestLight = (Value, [f32; 3], [f32; 4]);

/// The sphere study lit by KHR_lights_punctual lights.
fn render_lit(
    renderer: &mut Renderer,
    dir: &std::path::Path,
    extras: &Value,
    lights: &[TestLight],
) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<String>) {
    let text = atelier::scene::generate::sphere_study_gltf(
        extras,
        [ALBEDO[0] as f32, ALBEDO[1] as f32, ALBEDO[2] as f32, 1.0],
    );
    let mut doc: Value = serde_json::from_str(&text).unwrap();
    if !lights.is_empty() {
        doc["extensionsUsed"] = json!(["KHR_lights_punctual"]);
        doc["extensions"] = json!({"KHR_lights_punctual": {"lights": lights.iter().map(|l| l.0.clone()).collect::<Vec<_>>()}});
        for (i, (_, t, r)) in lights.iter().enumerate() {
            doc["nodes"].as_array_mut().unwrap().push(
                json!({"translation": t, "rotation": r, "extensions": {"KHR_lights_punctual": {"light": i}}}),
            );
            doc["scenes"][0]["nodes"]
                .as_array_mut()
                .unwrap()
                .push(json!(i + 1));
        }
    }
    // No ambient, and no cast shadows: the equations are defined without them
    // (self-shadowing near the terminator).
    let params = [
        ("ambient", ParamValue::Number(0.0)),
        ("shadows", ParamValue::Bool(false)),
    ];
    let (mut images, warnings) = common::render_study(
        renderer,
        dir,
        &serde_json::to_string(&doc).unwrap(),
        &params,
        SIZE,
        &["scene.color", "scene.normals", "scene.specular"],
    );
    let mask = images.pop().unwrap();
    let normals = images.pop().unwrap();
    let color = images.pop().unwrap();
    (color, normals, mask, warnings)
}

#[test]
fn equations_4_1_to_4_8_match_the_f64_reference_at_every_extreme() {
    let dir = tempfile::tempdir().unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let light = {
        let l = [-0.45f64, 0.75, 0.5];
        let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        [l[0] / len, l[1] / len, l[2] / len]
    };
    let none = json!({"specular_model": "none"});
    let mut cases = vec![none.clone()];
    let with = |k: &str, v: Value| {
        let mut c = none.clone();
        c[k] = v;
        c
    };
    for df in [0.0, 0.5, 1.0] {
        cases.push(with("diffuse_factor", json!(df)));
    }
    for sw in [-1.0, 0.0, 1e-9, 1e-3, 0.5, 1.0, 10.0, 1e6] {
        let mut c = with("shade_wrap", json!(sw));
        c["shade_color"] = json!([0.1, 0.2, 0.7]);
        cases.push(c);
    }
    for cw in [-1.0, 0.0, 1e-9, 0.5, 1.0, 10.0] {
        let mut c = with("cangiante_wrap", json!(cw));
        c["cangiante"] = json!(0.5);
        cases.push(c);
    }
    for dw in [-1.0, 0.0, 1e-9, 0.3, 1.0, 1e6] {
        let mut c = with("dilute_wrap", json!(dw));
        c["dilute"] = json!(0.8);
        c["paper_color"] = json!([0.95, 0.9, 0.8]);
        cases.push(c);
    }
    // Partial and full dilution towards a tinted paper.
    for d in [0.3, 1.0] {
        let mut c = with("dilute", json!(d));
        c["dilute_wrap"] = json!(0.5);
        c["paper_color"] = json!([0.95, 0.9, 0.8]);
        cases.push(c);
    }
    let mut over = with("shade_override", json!(true));
    over["shade_color"] = json!([0.0, 0.1, 0.4]);
    over["diffuse_factor"] = json!(0.7);
    cases.push(over);
    for case in &cases {
        let (color, normals, mask, _) = render(&mut renderer, dir.path(), case);
        let mut compared = 0;
        for px in 0..(SIZE * SIZE) as usize {
            if mask[px * 4 + 3] < 0.5 {
                continue;
            }
            // N·L from the sphere itself, not from the normals the GPU wrote: a wrong normal
            // transform moves the shading away from it.
            let (n, facing) =
                sphere_normal(px).unwrap_or_else(|| panic!("pixel {px} is off the sphere"));
            // At the silhouette the mesh's flat facets may face away while their smooth
            // normals still face the camera: the scene pass turns those normals around.
            if facing < 0.1 {
                continue;
            }
            let ndotl = n[0] * light[0] + n[1] * light[1] + n[2] * light[2];
            let written = [0, 1, 2].map(|c| f64::from(normals[px * 4 + c]));
            let off = (0..3)
                .map(|c| (written[c] - n[c]).powi(2))
                .sum::<f64>()
                .sqrt();
            // The mesh is a 32-ring UV sphere: its interpolated normals stray from the true
            // sphere's by up to half a facet where the view grazes it.
            let e = facet_error(facing);
            assert!(
                off <= e,
                "{case}: pixel {px}: written normal {written:?} is {off:.4} from the sphere's {n:?}"
            );
            let expected = reference(ndotl, case);
            let (lo, hi) = (reference(ndotl - e, case), reference(ndotl + e, case));
            for c in 0..3 {
                let got = f64::from(color[px * 4 + c]);
                let tol = 2e-3 + 2e-3 * expected[c].abs() + (hi[c] - lo[c]).abs() / 2.0;
                assert!(
                    (got - expected[c]).abs() <= tol,
                    "{case}: pixel {px} channel {c}: N·L {ndotl:.4}, GPU {got:.5}, f64 {:.5} (tolerance {tol:.5})",
                    expected[c]
                );
            }
            compared += 1;
        }
        assert!(compared > 500, "{case}: only {compared} pixels compared");
    }
}

/// The view-space normal of the sphere study's unit sphere at pixel `px`, from the geometry
/// alone: the importer frames bounds [-1, 1]^3 (half-diagonal r = √3) with a 40° vertical
/// field of view at 1.05 r / sin 20° from their centre (scene::Camera::framing). The ray
/// through the pixel's centre meets the sphere where the normal is the hit point minus the
/// centre. Returns the normal and the cosine between it and the view ray (`None` where the
/// ray misses).
fn sphere_normal(px: usize) -> Option<([f64; 3], f64)> {
    let size = f64::from(SIZE);
    let (x, y) = (
        (px % SIZE as usize) as f64 + 0.5,
        (px / SIZE as usize) as f64 + 0.5,
    );
    let half_fov = 20f64.to_radians();
    let distance = 3f64.sqrt() / half_fov.sin() * 1.05;
    // Rows run downward; the camera looks down -z.
    let ray = [
        (2.0 * x / size - 1.0) * half_fov.tan(),
        (1.0 - 2.0 * y / size) * half_fov.tan(),
        -1.0,
    ];
    // |t ray - (0, 0, -distance)| = 1.
    let a = ray[0] * ray[0] + ray[1] * ray[1] + 1.0;
    let b = -2.0 * distance;
    let c = distance * distance - 1.0;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / (2.0 * a);
    let n = [t * ray[0], t * ray[1], distance - t];
    let facing = -(n[0] * ray[0] + n[1] * ray[1] + n[2] * ray[2]) / a.sqrt();
    Some((n, facing))
}

/// How far a normal of the tessellated sphere may stray from the true sphere's where the
/// view meets the surface at cosine `facing`: the f16 target's rounding plus the facets'
/// curvature, which the ray sees from further away as it grazes them.
fn facet_error(facing: f64) -> f64 {
    2e-3 + 0.004 / facing.max(0.05)
}

#[test]
fn plain_gltf_renders_and_unknown_keys_are_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let (color, _, _, warnings) = render(&mut renderer, dir.path(), &Value::Null);
    assert!(warnings.is_empty(), "{warnings:?}");
    assert!(color.iter().any(|v| *v > 0.05));
    let (_, _, _, warnings) = render(
        &mut renderer,
        dir.path(),
        &json!({"diffuse_factor": 0.5, "sparkle": 3, "dilute": "lots"}),
    );
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("unknown extras key `sparkle`")),
        "{warnings:?}"
    );
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("extras key `dilute`: expected a finite number")),
        "{warnings:?}"
    );
    assert!(
        warnings[0].contains("study.gltf: material `study`"),
        "{warnings:?}"
    );
}

#[test]
fn specular_models_stay_finite_at_extreme_roll_offs() {
    let dir = tempfile::tempdir().unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    for model in ["blinn", "ward"] {
        for r in [0.0, 1e-9, 0.01, 1.0, 1e6] {
            let extras = json!({"specular_model": model, "specular_roll_off": r, "roll_off_u": r, "roll_off_v": r, "specular_diffusion": r, "specular_transparency": 0.0});
            // `render` asserts every target finite.
            render(&mut renderer, dir.path(), &extras);
        }
    }
}

#[test]
fn khr_lights_light_the_sphere() {
    let dir = tempfile::tempdir().unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let flat = json!({"specular_model": "none", "diffuse_factor": 0.7});
    // A directional light pointing straight down (-Y): rotate -Z onto -Y.
    let down = [
        -std::f32::consts::FRAC_1_SQRT_2,
        0.0,
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
    ];
    let (color, _, mask, warnings) = render_lit(
        &mut renderer,
        dir.path(),
        &flat,
        &[(
            json!({"type": "directional", "intensity": 1.0}),
            [0.0, 5.0, 0.0],
            down,
        )],
    );
    assert!(warnings.is_empty(), "{warnings:?}");
    let covered: Vec<usize> = (0..(SIZE * SIZE) as usize)
        .filter(|p| mask[p * 4 + 3] > 0.5)
        .collect();
    let (top, bottom) = (covered[0], covered[covered.len() - 1]);
    assert!(
        color[top * 4] > color[bottom * 4] + 0.1,
        "top {} bottom {}",
        color[top * 4],
        color[bottom * 4]
    );

    // A spot aimed away from the sphere leaves it unlit: C × (1 − d_f) everywhere (eq. 4.1, L = 0).
    let (color, _, mask, _) = render_lit(
        &mut renderer,
        dir.path(),
        &flat,
        &[(
            json!({"type": "spot", "intensity": 50.0, "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.3}}),
            [0.0, 0.0, 3.0],
            [0.0, 1.0, 0.0, 0.0],
        )],
    );
    for p in (0..(SIZE * SIZE) as usize).filter(|p| mask[p * 4 + 3] > 0.5) {
        for c in 0..3 {
            let expected = ALBEDO[c] * 0.3;
            assert!(
                (f64::from(color[p * 4 + c]) - expected).abs() < 2e-3,
                "pixel {p}: {} vs {expected}",
                color[p * 4 + c]
            );
        }
    }

    // The same spot turned towards the sphere lights it.
    let (color, _, mask, _) = render_lit(
        &mut renderer,
        dir.path(),
        &flat,
        &[(
            json!({"type": "spot", "intensity": 50.0, "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.3}}),
            [0.0, 0.0, 3.0],
            [0.0, 0.0, 0.0, 1.0],
        )],
    );
    let lit = (0..(SIZE * SIZE) as usize)
        .filter(|p| mask[p * 4 + 3] > 0.5)
        .any(|p| f64::from(color[p * 4]) > ALBEDO[0] * 0.3 + 0.05);
    assert!(lit, "a spot aimed at the sphere must light it");

    // More lights than the pass evaluates: a warning.
    let point = (
        json!({"type": "point", "intensity": 5.0, "range": 10.0}),
        [2.0, 2.0, 2.0],
        [0.0, 0.0, 0.0, 1.0],
    );
    let (_, _, _, warnings) = render_lit(&mut renderer, dir.path(), &flat, &vec![point; 5]);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("has 5 lights; the scene pass evaluates the first 4")),
        "{warnings:?}"
    );
}

/// The sphere study with its material edited by `edit` (normal maps, alpha modes).
fn render_edited(
    dir: &std::path::Path,
    extras: &Value,
    edit: impl Fn(&mut Value),
) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let text = atelier::scene::generate::sphere_study_gltf(extras, [0.6, 0.3, 0.15, 1.0]);
    let mut doc: Value = serde_json::from_str(&text).unwrap();
    edit(&mut doc);
    let mut renderer = Renderer::new_headless().unwrap();
    let (mut images, _) = common::render_study(
        &mut renderer,
        dir,
        &serde_json::to_string(&doc).unwrap(),
        &[],
        SIZE,
        &["scene.color", "scene.normals", "scene.specular"],
    );
    let mask = images.pop().unwrap();
    let normals = images.pop().unwrap();
    (images.pop().unwrap(), normals, mask)
}

/// A 2×2 PNG of one colour as a data URI.
fn png_uri(rgba: [u8; 4]) -> String {
    use base64::Engine;
    let img = image::RgbaImage::from_pixel(2, 2, image::Rgba(rgba));
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

fn with_normal_map(doc: &mut Value, rgba: [u8; 4]) {
    doc["images"] = json!([{"uri": png_uri(rgba)}]);
    doc["textures"] = json!([{"source": 0}]);
    doc["materials"][0]["normalTexture"] = json!({"index": 0});
}

#[test]
fn normal_maps_tilt_normals_with_the_bump_depth() {
    let dir = tempfile::tempdir().unwrap();
    let none = json!({"specular_model": "none"});
    let (_, plain, mask) = render_edited(dir.path(), &none, |_| {});
    // A flat normal map (0.5, 0.5, 1) changes nothing (up to its 8-bit rounding).
    let (_, flat, _) = render_edited(dir.path(), &none, |d| {
        with_normal_map(d, [128, 128, 255, 255])
    });
    let covered: Vec<usize> = (0..(SIZE * SIZE) as usize)
        .filter(|p| mask[p * 4 + 3] > 0.5)
        .collect();
    let diff = |a: &[f32], b: &[f32]| {
        covered
            .iter()
            .map(|p| {
                (0..3)
                    .map(|c| (a[p * 4 + c] - b[p * 4 + c]).abs())
                    .fold(0.0, f32::max)
            })
            .fold(0.0, f32::max)
    };
    assert!(
        diff(&plain, &flat) < 0.02,
        "flat map moved normals by {}",
        diff(&plain, &flat)
    );
    // A tilted map moves them; bump depth 0 flattens it again.
    let (_, tilted, _) = render_edited(dir.path(), &none, |d| {
        with_normal_map(d, [220, 128, 200, 255])
    });
    assert!(
        diff(&plain, &tilted) > 0.2,
        "tilted map moved normals by {}",
        diff(&plain, &tilted)
    );
    let zero = json!({"specular_model": "none", "bump_depth": 0.0});
    let (_, flattened, _) = render_edited(dir.path(), &zero, |d| {
        with_normal_map(d, [220, 128, 200, 255])
    });
    assert!(
        diff(&plain, &flattened) < 0.02,
        "bump depth 0 must flatten the map"
    );
    // Extremes of the bump depth stay finite (render_edited asserts it) and unit length.
    for bump in [-5.0, 5.0, 1e6, -1e6] {
        let e = json!({"specular_model": "ward", "bump_depth": bump, "invert_u": true, "invert_v": true});
        let (_, n, _) = render_edited(dir.path(), &e, |d| with_normal_map(d, [220, 40, 200, 255]));
        for p in &covered {
            let len = (n[p * 4].powi(2) + n[p * 4 + 1].powi(2) + n[p * 4 + 2].powi(2)).sqrt();
            assert!((len - 1.0).abs() < 0.01, "bump {bump}: normal length {len}");
        }
    }
}

#[test]
fn alpha_mask_cuts_the_surface() {
    let dir = tempfile::tempdir().unwrap();
    let none = json!({"specular_model": "none"});
    let set = |alpha: f64, mode: &'static str| {
        move |d: &mut Value| {
            d["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] =
                json!([0.6, 0.3, 0.15, alpha]);
            d["materials"][0]["alphaMode"] = json!(mode);
        }
    };
    let covered = |mask: &[f32]| {
        (0..(SIZE * SIZE) as usize)
            .filter(|p| mask[p * 4 + 3] > 0.5)
            .count()
    };
    let (_, _, opaque) = render_edited(dir.path(), &none, set(0.3, "OPAQUE"));
    assert!(covered(&opaque) > 500);
    let (_, _, masked) = render_edited(dir.path(), &none, set(0.3, "MASK"));
    assert_eq!(
        covered(&masked),
        0,
        "alpha 0.3 is below the default cut-off 0.5"
    );
    let (_, _, kept) = render_edited(dir.path(), &none, set(0.8, "BLEND"));
    assert_eq!(covered(&kept), covered(&opaque));
}

#[test]
fn the_key_light_casts_shadows() {
    let project = common::project();
    let graph = project.load_graph("graphs/framework.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let render = |renderer: &mut Renderer, shadows: bool| {
        let mut g = graph.clone();
        g.graph
            .nodes
            .get_mut("scene")
            .unwrap()
            .params
            .insert("shadows".into(), ParamValue::Bool(shadows));
        let request = RenderRequest {
            width: 128,
            height: 72,
            ..Default::default()
        };
        let r = renderer.render(&project, &g, &request).unwrap();
        assert_eq!(r.image.non_finite_count(), 0);
        r.image.data
    };
    let lit = render(&mut renderer, false);
    let shadowed = render(&mut renderer, true);
    // Shadows only ever remove key light: no pixel gets brighter, and the cast shadows of the
    // sphere and the box on the table darken a visible part of the frame.
    let mut darker = 0;
    for (a, b) in lit.chunks(4).zip(shadowed.chunks(4)) {
        for c in 0..3 {
            assert!(
                b[c] <= a[c] + 2e-3,
                "a pixel got brighter with shadows: {} > {}",
                b[c],
                a[c]
            );
        }
        if b[0] + 0.02 < a[0] {
            darker += 1;
        }
    }
    assert!(darker > 60, "only {darker} pixels in shadow");
}

#[test]
fn specular_maps_weight_the_highlight() {
    let dir = tempfile::tempdir().unwrap();
    let blinn = json!({"specular_model": "blinn", "specular_roll_off": 0.3, "specular_diffusion": 1.0, "specular_transparency": 0.0, "specular_map": 0});
    let with_map = |grey: u8| {
        move |d: &mut Value| {
            d["images"] = json!([{"uri": png_uri([grey, grey, grey, 255])}]);
            d["textures"] = json!([{"source": 0}]);
        }
    };
    let highlight = |spec: &[f32]| {
        (0..(SIZE * SIZE) as usize)
            .map(|p| spec[p * 4] + spec[p * 4 + 1] + spec[p * 4 + 2])
            .sum::<f32>()
    };
    let (_, _, white) = render_edited(dir.path(), &blinn, with_map(255));
    let (_, _, half) = render_edited(dir.path(), &blinn, with_map(128));
    let (_, _, black) = render_edited(dir.path(), &blinn, with_map(0));
    let no_map = json!({"specular_model": "blinn", "specular_roll_off": 0.3, "specular_diffusion": 1.0, "specular_transparency": 0.0});
    let (_, _, plain) = render_edited(dir.path(), &no_map, |_| {});
    let (w, h, b, p) = (
        highlight(&white),
        highlight(&half),
        highlight(&black),
        highlight(&plain),
    );
    assert!(p > 1.0, "the study has a highlight ({p})");
    assert!(
        (w - p).abs() <= 0.01 * p,
        "a white map keeps the highlight: {w} vs {p}"
    );
    // The map is data (not sRGB): 128/255 halves the highlight.
    assert!((h / p - 128.0 / 255.0).abs() < 0.02, "grey map: {h} vs {p}");
    assert!(b < 1e-3 * p, "a black map removes the highlight: {b}");
}

#[test]
fn a_specular_map_naming_a_missing_texture_is_a_warning() {
    let text = atelier::scene::generate::sphere_study_gltf(
        &json!({"specular_model": "blinn", "specular_map": 7}),
        [0.6, 0.3, 0.15, 1.0],
    );
    let scene =
        atelier::scene::load_from_bytes(text.as_bytes(), std::path::Path::new("."), "study.gltf")
            .expect("a bad map index does not fail the scene");
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("`specular_map` names texture 7")),
        "{:?}",
        scene.warnings
    );
}

// ---- Material overrides of a style (scene parameters) ----------------------------------

/// The default key light's direction in view space (towards the light), as the scene pass
/// places it without KHR lights.
fn key_light() -> [f64; 3] {
    let l = [-0.45f64, 0.75, 0.5];
    let len = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
    [l[0] / len, l[1] / len, l[2] / len]
}

/// The sphere study with material `extras` and the style's overrides (scene parameters) on
/// top, without ambient or cast shadows; returns the colour, normals, specular and diffuse
/// targets.
fn render_overridden(
    renderer: &mut Renderer,
    dir: &std::path::Path,
    extras: &Value,
    overrides: &[(&str, ParamValue)],
) -> [Vec<f32>; 4] {
    let text = atelier::scene::generate::sphere_study_gltf(
        extras,
        [ALBEDO[0] as f32, ALBEDO[1] as f32, ALBEDO[2] as f32, 1.0],
    );
    let mut params = vec![
        ("ambient", ParamValue::Number(0.0)),
        ("shadows", ParamValue::Bool(false)),
    ];
    params.extend(overrides.iter().cloned());
    let (images, _) = common::render_study(
        renderer,
        dir,
        &text,
        &params,
        SIZE,
        &[
            "scene.color",
            "scene.normals",
            "scene.specular",
            "scene.diffuse",
        ],
    );
    images.try_into().unwrap()
}

/// An override's effect on one value as docs/material.md states it: the object's own value
/// moved towards the style's by the mix.
fn blend(own: f64, style: f64, mix: f64) -> f64 {
    own + (style - own) * mix
}

#[test]
// One f64 reference per override equation (4.1–4.8), side by side with the render they check.
#[allow(clippy::too_many_lines)]
fn style_material_overrides_change_every_object_as_the_thesis_equations_say() {
    let dir = tempfile::tempdir().unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let light = key_light();
    // The object's own material.
    let own = json!({"specular_model": "none", "diffuse_factor": 0.8, "shade_wrap": 0.2,
        "shade_color": [0.5, 0.1, 0.0], "cangiante": 0.1, "dilute": 0.2,
        "paper_color": [0.95, 0.9, 0.8]});
    let num = |x: f64| ParamValue::Number(x);
    let rgb = |c: [f64; 3]| ParamValue::Vector(c.to_vec());
    let with = |edits: &[(&str, Value)]| {
        let mut m = own.clone();
        for (k, v) in edits {
            m[*k] = v.clone();
        }
        m
    };
    let tint = [0.2, 0.5, 1.0];
    // (overrides, the material every object should end up with, its base colour).
    type Case<'a> = (Vec<(&'a str, ParamValue)>, Value, [f64; 3]);
    let cases: Vec<Case> = vec![
        (
            vec![
                ("diffuse_factor", num(0.2)),
                ("diffuse_factor_mix", num(1.0)),
            ],
            with(&[("diffuse_factor", json!(0.2))]),
            ALBEDO,
        ),
        (
            vec![
                ("diffuse_factor", num(0.2)),
                ("diffuse_factor_mix", num(0.5)),
            ],
            with(&[("diffuse_factor", json!(blend(0.8, 0.2, 0.5)))]),
            ALBEDO,
        ),
        (
            vec![("tint", rgb(tint)), ("tint_mix", num(0.75))],
            own.clone(),
            [0, 1, 2].map(|i| ALBEDO[i] * ((1.0 - 0.75) + 0.75 * tint[i])),
        ),
        (
            vec![
                ("shade_wrap", num(0.7)),
                ("shade_wrap_mix", num(1.0)),
                ("shade_color", rgb([0.1, 0.2, 0.7])),
                ("shade_color_mix", num(1.0)),
            ],
            with(&[
                ("shade_wrap", json!(0.7)),
                ("shade_color", json!([0.1, 0.2, 0.7])),
            ]),
            ALBEDO,
        ),
        (
            vec![
                ("shade_color", rgb([0.0, 0.0, 1.0])),
                ("shade_color_mix", num(0.5)),
            ],
            with(&[(
                "shade_color",
                json!([
                    blend(0.5, 0.0, 0.5),
                    blend(0.1, 0.0, 0.5),
                    blend(0.0, 1.0, 0.5)
                ]),
            )]),
            ALBEDO,
        ),
        (
            vec![
                ("cangiante", num(0.5)),
                ("cangiante_mix", num(1.0)),
                ("dilute", num(0.9)),
                ("dilute_mix", num(0.5)),
            ],
            with(&[
                ("cangiante", json!(0.5)),
                ("dilute", json!(blend(0.2, 0.9, 0.5))),
            ]),
            ALBEDO,
        ),
        // MNPR's charcoal material as a style: black tint, diffuse factor 0.8765.
        (
            vec![
                ("tint", rgb([0.0; 3])),
                ("tint_mix", num(1.0)),
                ("diffuse_factor", num(0.8765)),
                ("diffuse_factor_mix", num(1.0)),
            ],
            with(&[("diffuse_factor", json!(0.8765))]),
            [0.0; 3],
        ),
    ];
    for (overrides, material, albedo) in &cases {
        let [color, normals, specular, diffuse] =
            render_overridden(&mut renderer, dir.path(), &own, overrides);
        let df = material["diffuse_factor"].as_f64().unwrap();
        let mut compared = 0;
        for px in 0..(SIZE * SIZE) as usize {
            if specular[px * 4 + 3] < 0.5 {
                continue;
            }
            let n = [0, 1, 2].map(|c| f64::from(normals[px * 4 + c]));
            let ndotl = n[0] * light[0] + n[1] * light[1] + n[2] * light[2];
            let expected = reference_with(*albedo, ndotl, material);
            // The normals target is f16: allow for its rounding where the result is steep in N·L.
            let e = 3e-3;
            let (lo, hi) = (
                reference_with(*albedo, ndotl - e, material),
                reference_with(*albedo, ndotl + e, material),
            );
            for c in 0..3 {
                let got = f64::from(color[px * 4 + c]);
                let tol = 2e-3 + 2e-3 * expected[c].abs() + (hi[c] - lo[c]).abs() / 2.0;
                assert!(
                    (got - expected[c]).abs() <= tol,
                    "{overrides:?}: pixel {px} channel {c}: N·L {ndotl:.4}, GPU {got:.5}, f64 {:.5} (tolerance {tol:.5})",
                    expected[c]
                );
            }
            // The diffuse target is D of eq. 4.1 with the overridden d_f (key light 1, no ambient).
            let d = df * (ndotl.max(0.0) - 1.0) + 1.0;
            let got = f64::from(diffuse[px * 4]);
            assert!(
                (got - d).abs() <= 2e-3 + df * e,
                "{overrides:?}: pixel {px}: D {got:.5}, eq. 4.1 {d:.5}"
            );
            compared += 1;
        }
        assert!(
            compared > 500,
            "{overrides:?}: only {compared} pixels compared"
        );
    }
}

#[test]
fn the_specular_transparency_override_fades_every_highlight() {
    let dir = tempfile::tempdir().unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let shiny =
        json!({"specular_model": "blinn", "specular_roll_off": 0.3, "specular_transparency": 0.0});
    let num = |x: f64| ParamValue::Number(x);
    let [_, _, full, _] = render_overridden(&mut renderer, dir.path(), &shiny, &[]);
    let peak = (0..(SIZE * SIZE) as usize)
        .map(|p| full[p * 4])
        .fold(0.0f32, f32::max);
    assert!(peak > 0.5, "the study has a highlight ({peak})");
    for (transparency, mix) in [(1.0, 1.0), (1.0, 0.5), (0.6, 0.5)] {
        let [_, _, faded, _] = render_overridden(
            &mut renderer,
            dir.path(),
            &shiny,
            &[
                ("specular_transparency", num(transparency)),
                ("specular_transparency_mix", num(mix)),
            ],
        );
        // Highlight × (1 − transparency), the transparency blended from the object's 0.
        let keep = 1.0 - blend(0.0, transparency, mix);
        for p in 0..(SIZE * SIZE) as usize {
            for c in 0..3 {
                let (got, want) = (
                    f64::from(faded[p * 4 + c]),
                    f64::from(full[p * 4 + c]) * keep,
                );
                assert!(
                    (got - want).abs() <= 1e-3 + 2e-3 * want,
                    "transparency {transparency} mix {mix}: pixel {p}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn default_overrides_leave_every_pixel_identical() {
    let dir = tempfile::tempdir().unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let own = json!({"specular_model": "blinn", "specular_roll_off": 0.3, "diffuse_factor": 0.6,
        "shade_wrap": 0.4, "shade_color": [0.3, 0.06, 0.12], "cangiante": 0.2, "dilute": 0.5,
        "specular_transparency": 0.2});
    let num = |x: f64| ParamValue::Number(x);
    let rgb = |c: [f64; 3]| ParamValue::Vector(c.to_vec());
    let authored = render_overridden(&mut renderer, dir.path(), &own, &[]);
    // Every override value far from the object's, every mix at its default 0.
    let unmixed = render_overridden(
        &mut renderer,
        dir.path(),
        &own,
        &[
            ("tint", rgb([0.1, 0.9, 0.3])),
            ("diffuse_factor", num(0.05)),
            ("shade_wrap", num(1.0)),
            ("shade_color", rgb([1.0, 0.0, 1.0])),
            ("cangiante", num(1.0)),
            ("dilute", num(1.0)),
            ("specular_transparency", num(0.0)),
        ],
    );
    for (target, (a, b)) in ["color", "normals", "specular", "diffuse"]
        .iter()
        .zip(authored.iter().zip(&unmixed))
    {
        let differing = a
            .iter()
            .zip(b)
            .filter(|(x, y)| x.to_bits() != y.to_bits())
            .count();
        assert_eq!(
            differing, 0,
            "scene.{target}: {differing} values changed with every mix 0"
        );
    }
    // The same overrides mixed in do change the picture (the comparison can fail).
    let mixed = render_overridden(
        &mut renderer,
        dir.path(),
        &own,
        &[("tint", rgb([0.1, 0.9, 0.3])), ("tint_mix", num(1.0))],
    );
    assert!(
        authored[0]
            .iter()
            .zip(&mixed[0])
            .any(|(x, y)| (x - y).abs() > 0.05)
    );
}

#[test]
fn check_plan_lists_the_material_overrides_in_use() {
    let project = common::project();
    let mut loaded = project.load_graph("graphs/framework.ron").unwrap();
    let request = atelier::compile::Request {
        width: 64,
        height: 64,
        ..Default::default()
    };
    let plan = atelier::compile::compile(&loaded.graph, &project.registry, &request).unwrap();
    assert!(plan.material_overrides.is_empty());
    assert!(
        plan.describe()
            .contains("material overrides of `scene`: none (every object as authored)"),
        "{}",
        plan.describe()
    );
    let scene = loaded.graph.nodes.get_mut("scene").unwrap();
    for (k, v) in [
        ("tint", ParamValue::Vector(vec![0.0, 0.0, 0.0])),
        ("tint_mix", ParamValue::Number(1.0)),
        ("diffuse_factor", ParamValue::Number(0.9)),
        // A value without a mix changes nothing and is not listed.
        ("shade_wrap", ParamValue::Number(0.5)),
    ] {
        scene.params.insert(k.to_string(), v);
    }
    let plan = atelier::compile::compile(&loaded.graph, &project.registry, &request).unwrap();
    let listed: Vec<&str> = plan
        .material_overrides
        .iter()
        .map(|o| o.param.as_str())
        .collect();
    assert_eq!(listed, ["tint"]);
    assert!(
        plan.describe()
            .contains("material overrides of `scene`: tint = (0, 0, 0) × mix 1"),
        "{}",
        plan.describe()
    );
}
