//! Control maps M_fx = N + M + P (thesis 6.1): vertex values, procedural noise and proxies
//! add up in the right channel; proxies never reach colour or depth.

use crate::common;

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

/// A proxy made in the editor (the scene's art-direction sidecar) adds its control value
/// inside its screen footprint only; colour and depth stay bit for bit the same.
#[test]
fn an_art_direction_proxy_changes_the_control_map_only_inside_its_footprint() {
    use atelier::scene::art::{Primitive, ProxyShape, SceneArt, path_for};
    let dir = tempfile::tempdir().unwrap();
    let gltf = atelier::scene::generate::sphere_study_gltf(&Value::Null, [0.5, 0.5, 0.5, 1.0]);
    let targets = ["scene.color", "scene.depth", "scene.pigment_ctrl"];
    let mut renderer = Renderer::new_headless().unwrap();
    let (before, _) = common::render_study(&mut renderer, dir.path(), &gltf, &[], SIZE, &targets);
    let proxy = ProxyShape {
        name: "glaze".to_string(),
        primitive: Primitive::Box,
        center: [0.7, 0.5, 0.4],
        size: [0.6, 0.5, 0.5],
        feather: 0.0,
        controls: [("pigment.density".to_string(), 0.8)].into_iter().collect(),
    };
    let art = SceneArt {
        proxies: vec![proxy.clone()],
        ..SceneArt::new()
    };
    let scene_file = dir.path().join("study.gltf");
    art.write(&path_for(&scene_file)).unwrap();
    let (after, warnings) =
        common::render_study(&mut renderer, dir.path(), &gltf, &[], SIZE, &targets);
    assert!(warnings.is_empty(), "{warnings:?}");
    assert!(before[0] == after[0], "the proxy changed the colour target");
    assert!(before[1] == after[1], "the proxy changed the depth target");
    // The footprint: the box's corners projected with the scene's camera.
    let scene = atelier::scene::load_gltf(&scene_file).unwrap();
    let clip = scene.camera.projection(1.0) * scene.camera.view();
    let (mut lo, mut hi) = (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN));
    for k in 0..8 {
        let corner = glam::Vec3::new(
            if k & 1 == 0 { -0.5 } else { 0.5 },
            if k & 2 == 0 { -0.5 } else { 0.5 },
            if k & 4 == 0 { -0.5 } else { 0.5 },
        ) * glam::Vec3::from(proxy.size)
            + glam::Vec3::from(proxy.center);
        let ndc = clip.project_point3(corner);
        let p = glam::Vec2::new((ndc.x + 1.0) * 0.5, (1.0 - ndc.y) * 0.5) * SIZE as f32;
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let (mut inside, mut changed) = (0, 0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let d = px(&after[2], x, y)[2] - px(&before[2], x, y)[2];
            let centre = glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let in_footprint = centre.cmpge(lo - 1.0).all() && centre.cmple(hi + 1.0).all();
            if d.abs() > 1e-4 {
                changed += 1;
                assert!(
                    in_footprint,
                    "pixel ({x}, {y}) outside the proxy changed by {d}"
                );
                assert!(
                    (d - 0.8).abs() < 1e-3,
                    "pixel ({x}, {y}): the proxy added {d}, not 0.8"
                );
            }
            if in_footprint {
                inside += 1;
            }
        }
    }
    assert!(
        changed > 40 && changed <= inside,
        "{changed} pixels changed, {inside} in the footprint"
    );
    // The other channels of the map are untouched.
    for y in 0..SIZE {
        for x in 0..SIZE {
            let (a, b) = (px(&after[2], x, y), px(&before[2], x, y));
            assert_eq!([a[0], a[1], a[3]], [b[0], b[1], b[3]], "({x}, {y})");
        }
    }
}
