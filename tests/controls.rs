//! Control maps M_fx = N + M + P (thesis 6.1): vertex values, procedural noise and proxies
//! add up in the right channel; proxies never reach colour or depth.

mod common;

use atelier::graph::ParamValue;
use atelier::render::Renderer;
use atelier::scene::generate::{StudyProxy, sphere_study_gltf_with};
use serde_json::{Value, json};

const SIZE: u32 = 64;

fn render(dir: &std::path::Path, gltf: &str, target: &str) -> Vec<f32> {
    let mut renderer = Renderer::new_headless().unwrap();
    let (mut images, _) = common::render_study(
        &mut renderer,
        dir,
        gltf,
        &[("ambient", ParamValue::Number(0.2))],
        SIZE,
        &[target],
    );
    images.remove(0)
}

fn px(data: &[f32], x: u32, y: u32) -> [f32; 4] {
    let i = ((y * SIZE + x) * 4) as usize;
    [data[i], data[i + 1], data[i + 2], data[i + 3]]
}

#[test]
fn vertex_values_noise_and_proxies_add_up_in_their_channels() {
    let dir = tempfile::tempdir().unwrap();
    let base = [0.5, 0.5, 0.5, 1.0];
    // M: pigment density 0.3 and edge width −0.2 on every vertex.
    let mut m = [[0.0f32; 4]; 4];
    m[0][2] = 0.3;
    m[2][1] = -0.2;
    // N: noise on pigment density with no amplitude, only its offset (+0.2).
    let extras =
        json!({"noise": {"pigment.density": {"intensity": 0.0, "offset": 0.2, "mode": "3d"}}});
    // P: a small proxy in front of the sphere's centre adding 0.4 to pigment density.
    let mut p = [[0.0f32; 4]; 4];
    p[0][2] = 0.4;
    let proxy = StudyProxy {
        center: [0.0, 0.0, 1.6],
        radius: 0.35,
        controls: p,
        feather: 0.0,
    };
    let with_proxy = sphere_study_gltf_with(&extras, base, Some(m), Some(proxy));
    let pigment = render(dir.path(), &with_proxy, "scene.pigment_ctrl");
    let edge = render(dir.path(), &with_proxy, "scene.edge_ctrl");
    let mask = render(dir.path(), &with_proxy, "scene.specular");
    // Where the proxy covers the sphere the density is highest; elsewhere on the sphere it is
    // M + N only.
    let covered: Vec<(u32, u32)> = (0..SIZE)
        .flat_map(|y| (0..SIZE).map(move |x| (x, y)))
        .filter(|&(x, y)| px(&mask, x, y)[3] > 0.5)
        .collect();
    let density = |&(x, y): &(u32, u32)| px(&pigment, x, y)[2];
    let (cx, cy) = *covered
        .iter()
        .max_by(|a, b| density(a).total_cmp(&density(b)))
        .unwrap();
    let centre = px(&pigment, cx, cy);
    assert!(
        (centre[2] - 0.9).abs() < 2e-3,
        "M + N + P = 0.3 + 0.2 + 0.4 under the proxy, got {}",
        centre[2]
    );
    let low = covered.iter().map(density).fold(f32::MAX, f32::min);
    assert!(
        (low - 0.5).abs() < 2e-3,
        "M + N = 0.5 away from the proxy, got {low}"
    );
    let under = covered
        .iter()
        .filter(|p| (density(p) - 0.9).abs() < 2e-3)
        .count();
    assert!(
        under > 20 && under < covered.len() / 2,
        "the proxy covers part of the sphere ({under} px)"
    );
    assert_eq!(
        (centre[0], centre[1]),
        (0.0, 0.0),
        "other pigment channels untouched"
    );
    assert!(
        (px(&edge, cx, cy)[1] + 0.2).abs() < 2e-3,
        "edge width stays −0.2"
    );
    assert_eq!(px(&edge, cx, cy)[0], 0.0);

    // The proxy never reaches colour or depth.
    let without = sphere_study_gltf_with(&extras, base, Some(m), None);
    for target in ["scene.color", "scene.depth"] {
        assert_eq!(
            render(dir.path(), &with_proxy, target),
            render(dir.path(), &without, target),
            "{target} must not see the proxy"
        );
    }
}

#[test]
fn noise_varies_within_its_amplitude_and_follows_the_object() {
    let dir = tempfile::tempdir().unwrap();
    for mode in ["3d", "2d"] {
        let extras: Value = json!({"noise": {"substrate.distortion": {"intensity": 100.0, "scale": 4.0, "mode": mode}}});
        let gltf = sphere_study_gltf_with(&extras, [0.5; 4], None, None);
        let substrate = render(dir.path(), &gltf, "scene.substrate_ctrl");
        let mask = render(dir.path(), &gltf, "scene.specular");
        let values: Vec<f32> = (0..(SIZE * SIZE) as usize)
            .filter(|p| mask[p * 4 + 3] > 0.5)
            .map(|p| substrate[p * 4])
            .collect();
        let (lo, hi) = values
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
        assert!(hi - lo > 0.3, "{mode}: noise must vary ({lo}..{hi})");
        assert!(
            lo >= -1.05 && hi <= 1.05,
            "{mode}: noise within ±intensity/100 ({lo}..{hi})"
        );
        // Only its channel moves.
        assert!(
            (0..(SIZE * SIZE) as usize)
                .all(|p| substrate[p * 4 + 1] == 0.0 && substrate[p * 4 + 2] == 0.0)
        );
    }
    // Unknown channels are warnings, not failures.
    let mut p = atelier::scene::material::Painterly::from_pbr(0.5, 0.0);
    let w = p.apply_extras(
        &json!({"noise": {"pigment.sparkle": {"intensity": 1.0}}}),
        "m",
    );
    assert!(
        w[0].contains("unknown noise channel `pigment.sparkle`"),
        "{w:?}"
    );
}
