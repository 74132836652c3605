//! Golden renders: `tests/golden/manifest.ron`, in the same format and through the same code
//! as users' `atelier ci`, compared by FLIP (nv-flip).
//!
//! Two bounds. The manifest's thresholds (the `atelier ci` defaults, mean FLIP 0.01 / p99 0.1)
//! leave room for other rasterizers' edge differences. On the renderer the references were
//! made with, a software rasterizer (lavapipe), a render is exact (mean FLIP 0), so there the
//! goldens must also stay under [`SAME_RENDERER_MAX_MEAN_FLIP`] / [`SAME_RENDERER_MAX_P99_FLIP`],
//! which see a one-parameter nudge of a few per cent. The calibration below measures both on
//! deliberate small defects; docs/robustness.md, "Thresholds", quotes the figures (printed by
//! `cargo test --test it golden:: -- --nocapture`).
//! Approve a new look: `cargo run -- ci tests/golden/manifest.ron --update`.

use crate::common;

use atelier::ci::{self, DEFAULT_MAX_MEAN_FLIP, DEFAULT_MAX_P99_FLIP, RunOptions};
use atelier::compare::{compare_rgb8, read_rgb8, rgba_to_rgb};
use atelier::graph::ParamValue;
use atelier::image_io::to_rgba8;
use atelier::render::{RenderRequest, Renderer};

/// Bounds on the reference renderer (a CPU adapter: lavapipe), where an unchanged render gives
/// exactly 0. They leave room for last-bit noise from another lavapipe build (one level on 1 %
/// of the pixels measures mean 0.0010, p99 0.0078; on 0.25 %, 0.0003 and 0.0057) and catch
/// every defect of [`NUDGES`].
const SAME_RENDERER_MAX_MEAN_FLIP: f32 = 0.001;
const SAME_RENDERER_MAX_P99_FLIP: f32 = 0.01;

/// Whether `renderer` is the kind of device the references were rendered on.
fn is_reference_renderer(renderer: &Renderer) -> bool {
    renderer.context().info.device_type == wgpu::DeviceType::Cpu
}

#[test]
fn golden_manifest_matches_its_references() {
    let manifest = common::root().join("tests/golden/manifest.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    let results = ci::run(&manifest, &mut renderer, &RunOptions::default()).unwrap();
    assert!(results.len() >= 5);
    let strict = is_reference_renderer(&renderer);
    let failures: Vec<String> = results
        .iter()
        .filter_map(|r| {
            let beyond_strict = r.comparison.as_ref().is_some_and(|c| {
                c.mean_flip > SAME_RENDERER_MAX_MEAN_FLIP || c.p99_flip > SAME_RENDERER_MAX_P99_FLIP
            });
            if !r.passed() {
                Some(r.line())
            } else if strict && beyond_strict {
                Some(format!(
                    "{}, beyond the reference renderer's bounds",
                    r.line()
                ))
            } else {
                None
            }
        })
        .collect();
    if !failures.is_empty() {
        let dir = common::root().join("target/golden-report");
        let _ = ci::write_report(&dir, &manifest, &results);
        panic!(
            "golden renders differ (report in {}; on the reference renderer the bounds are mean \
             FLIP {SAME_RENDERER_MAX_MEAN_FLIP} / p99 {SAME_RENDERER_MAX_P99_FLIP}):\n{}",
            dir.display(),
            failures.join("\n")
        );
    }
}

#[test]
fn the_threshold_catches_a_visible_change() {
    let project = common::project();
    let mut loaded = project.load_graph("graphs/framework.ron").unwrap();
    loaded
        .graph
        .nodes
        .get_mut("scene")
        .unwrap()
        .params
        .insert("ambient".into(), ParamValue::Number(0.3));
    let mut renderer = Renderer::new_headless().unwrap();
    let request = RenderRequest {
        width: 256,
        height: 256,
        ..Default::default()
    };
    let r = renderer.render(&project, &loaded, &request).unwrap();
    let changed = rgba_to_rgb(&to_rgba8(&r.image, r.socket_type));
    let (reference, w, h) = read_rgb8(&common::root().join("tests/golden/framework.png")).unwrap();
    let c = compare_rgb8(&reference, &changed, (w, h), (256, 256)).unwrap();
    assert!(
        c.mean_flip > DEFAULT_MAX_MEAN_FLIP,
        "a 20 % ambient change must fail the golden test (mean FLIP {:.4})",
        c.mean_flip
    );
}

/// Small deliberate defects of the golden cases, through the same `ci::run` as the goldens: one
/// exposed parameter of one node nudged a little (case, parameter, value; the graph's default
/// in the comment), and whether the manifest's default thresholds see it (the bounds of the
/// reference renderer see them all).
const NUDGES: &[(&str, &str, f64, bool)] = &[
    // edge darkening intensity 1.0 → 1.1, → 1.02
    ("watercolor", "edge_darkening", 1.1, false),
    ("watercolor", "edge_darkening", 1.02, false),
    // pigment density 1.0 → 1.1, → 1.02
    ("watercolor", "pigment_density", 1.1, true),
    ("watercolor", "pigment_density", 1.02, false),
    // paper shading 0.5 → 0.55, → 0.51
    ("watercolor", "substrate_shading", 0.55, true),
    ("watercolor", "substrate_shading", 0.51, true),
    // light across the paper from 180° → 190°, → 182°
    ("watercolor", "substrate_light_dir", 190.0, true),
    ("watercolor", "substrate_light_dir", 182.0, false),
    // saturation 1.0 → 1.05, → 1.01
    ("watercolor", "saturation", 1.05, true),
    ("watercolor", "saturation", 1.01, false),
    // dry-brush threshold 5 → 5.5: a few pixels of the paper's peaks
    ("watercolor", "dry_brush_threshold", 5.5, false),
    // bleeding radius 10 → 11 px
    ("watercolor", "bleeding_radius", 11.0, false),
    ("oil", "saturation", 1.05, true),
    ("oil", "saturation", 1.01, false),
    // paper shading 0.5 → 0.55
    ("charcoal", "substrate_shading", 0.55, true),
    // glow factor 0.5 → 0.55, → 0.51
    ("soft_glow", "glow", 0.55, true),
    ("soft_glow", "glow", 0.51, false),
];

/// The golden manifest's cases with `exposed` values set, written as a manifest of their own
/// (absolute paths: it lives in a temporary folder) and run by `ci::run`.
fn run_nudged(nudges: &[(&str, &str, f64, bool)]) -> Vec<ci::CaseResult> {
    let golden = common::root().join("tests/golden");
    let manifest = atelier::ci::load_manifest(&golden.join("manifest.ron")).unwrap();
    let mut cases = String::new();
    for (case, param, value, _) in nudges {
        let c = manifest.cases.iter().find(|c| c.name == *case).unwrap();
        assert!(c.scene.is_none() && c.preset.is_none() && c.target.is_none());
        cases.push_str(&format!(
            "(name: \"{case}-{param}-{value}\", graph: \"{}\", size: ({}, {}), quality: {}, \
             exposed: {{\"{param}\": {value:?}}}, reference: \"{}\"),\n",
            golden.join(&c.graph).display(),
            c.size.0,
            c.size.1,
            format!("{:?}", c.quality).to_lowercase(),
            golden.join(&c.reference).display(),
        ));
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nudged.ron");
    std::fs::write(&path, format!("Manifest(cases: [\n{cases}])\n")).unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    ci::run(&path, &mut renderer, &RunOptions::default()).unwrap()
}

/// Calibration of the FLIP thresholds on deliberate small defects: every nudge in [`NUDGES`]
/// fails the bounds of the reference renderer, and the manifest's defaults see the ones marked
/// so (the others are their blind spot, described in docs/robustness.md, "Thresholds"). The
/// measured figures are printed (`--nocapture`).
#[test]
fn the_thresholds_catch_one_nudged_parameter() {
    let results = run_nudged(NUDGES);
    eprintln!("| defect | mean FLIP | p99 FLIP | defaults (0.01 / 0.1) | reference renderer |");
    eprintln!("|---|---:|---:|---|---|");
    let mut wrong = Vec::new();
    for (r, (.., seen_by_default)) in results.iter().zip(NUDGES) {
        let c = r
            .comparison
            .as_ref()
            .unwrap_or_else(|| panic!("{}: {:?}", r.name, r.outcome));
        let strict_sees =
            c.mean_flip > SAME_RENDERER_MAX_MEAN_FLIP || c.p99_flip > SAME_RENDERER_MAX_P99_FLIP;
        let verdict = |seen: bool| if seen { "fails" } else { "passes" };
        eprintln!(
            "| {} | {:.4} | {:.4} | {} | {} |",
            r.name,
            c.mean_flip,
            c.p99_flip,
            verdict(!r.passed()),
            verdict(strict_sees)
        );
        if !strict_sees {
            wrong.push(format!(
                "{}: the reference renderer's bounds miss it",
                r.line()
            ));
        }
        if r.passed() == *seen_by_default {
            wrong.push(format!(
                "{}: expected the defaults to {} it (update NUDGES and docs/robustness.md)",
                r.line(),
                if *seen_by_default { "see" } else { "miss" }
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// What the FLIP thresholds cannot see: a small patch of completely wrong pixels. The
/// reference with a black square painted over it, compared with itself; the square sizes
/// bracket the patch the p99 threshold starts to catch (1 % of the pixels).
#[test]
fn the_threshold_sees_wrong_patches_from_one_percent_of_the_image() {
    let (reference, w, h) = read_rgb8(&common::root().join("tests/golden/watercolor.png")).unwrap();
    eprintln!(
        "| black square on watercolor.png | share of pixels | mean FLIP | p99 FLIP | verdict |"
    );
    eprintln!("|---|---:|---:|---:|---|");
    let mut verdicts = Vec::new();
    for side in [4u32, 8, 16, 24, 32] {
        let mut patched = reference.clone();
        // In the middle of the still life, where the picture is not paper-white.
        let (x0, y0) = (w / 2 - side / 2, h / 2 - side / 2);
        for y in y0..y0 + side {
            for x in x0..x0 + side {
                let i = 3 * (y * w + x) as usize;
                patched[i..i + 3].copy_from_slice(&[0, 0, 0]);
            }
        }
        let c = compare_rgb8(&reference, &patched, (w, h), (w, h)).unwrap();
        let caught = c.mean_flip > DEFAULT_MAX_MEAN_FLIP || c.p99_flip > DEFAULT_MAX_P99_FLIP;
        let share = f64::from(side * side) / f64::from(w * h);
        eprintln!(
            "| {side}×{side} px | {:.2} % | {:.4} | {:.4} | {} |",
            share * 100.0,
            c.mean_flip,
            c.p99_flip,
            if caught { "fails" } else { "passes" }
        );
        verdicts.push((share, caught));
    }
    // Last-bit noise, as another lavapipe build might give: one or two levels on a share of
    // the pixels. Printed for docs/robustness.md; a sparse one stays within the reference
    // renderer's bounds.
    for (levels, every) in [(1u8, 20usize), (1, 100), (1, 400), (2, 400), (1, 2000)] {
        let mut noisy = reference.clone();
        for (i, px) in noisy.chunks_exact_mut(3).enumerate() {
            if (i * 7 + i / w as usize * 13).is_multiple_of(every) {
                for c in px {
                    *c = if *c > 127 { *c - levels } else { *c + levels };
                }
            }
        }
        let c = compare_rgb8(&reference, &noisy, (w, h), (w, h)).unwrap();
        let within =
            c.mean_flip <= SAME_RENDERER_MAX_MEAN_FLIP && c.p99_flip <= SAME_RENDERER_MAX_P99_FLIP;
        eprintln!(
            "| ±{levels} level(s) on every {every}th pixel | {:.2} % | {:.4} | {:.4} | {} (reference renderer) |",
            100.0 / every as f64,
            c.mean_flip,
            c.p99_flip,
            if within { "passes" } else { "fails" }
        );
        if levels == 1 && every >= 400 {
            assert!(
                within,
                "one level on every {every}th pixel fails the reference renderer's bounds"
            );
        }
    }
    // The p99 threshold sees a defect once it covers more than 1 % of the image …
    for (share, caught) in &verdicts {
        if *share > 0.011 {
            assert!(caught, "a wrong patch of {:.2} % passes", share * 100.0);
        }
    }
    // … and the small ones pass: this is the blind spot docs/robustness.md describes. Should
    // the thresholds be tightened until they see it, this assertion tells to update the doc.
    assert!(
        verdicts
            .iter()
            .any(|(share, caught)| *share < 0.005 && !caught),
        "a patch under 0.5 % is now caught: update docs/robustness.md, \"Thresholds\""
    );
}
