//! Golden renders: `tests/golden/manifest.ron`, in the same format and through the same code
//! as users' `atelier ci`, compared by FLIP (nv-flip).
//!
//! Threshold calibration (lavapipe, 256x256 framework graph): the same build renders the
//! reference exactly (mean FLIP 0). A 20 % change of the scene's ambient light — a change an
//! artist would notice — measures mean FLIP 0.035, p99 0.12 (asserted below to stay above the
//! threshold), so the default threshold of 0.01 mean / 0.1 p99 leaves room for other
//! rasterizers' edge differences while catching visible changes.
//! Approve a new look: `cargo run -- ci tests/golden/manifest.ron --update`.

use crate::common;

use atelier::ci::{self, DEFAULT_MAX_MEAN_FLIP, RunOptions};
use atelier::compare::{compare_rgb8, read_rgb8, rgba_to_rgb};
use atelier::graph::ParamValue;
use atelier::image_io::to_rgba8;
use atelier::render::{RenderRequest, Renderer};

#[test]
fn golden_manifest_matches_its_references() {
    let manifest = common::root().join("tests/golden/manifest.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    let results = ci::run(&manifest, &mut renderer, &RunOptions::default()).unwrap();
    assert!(results.len() >= 5);
    let failures: Vec<String> = results
        .iter()
        .filter(|r| !r.passed())
        .map(|r| r.line())
        .collect();
    if !failures.is_empty() {
        let dir = common::root().join("target/golden-report");
        let _ = ci::write_report(&dir, &manifest, &results);
        panic!(
            "golden renders differ (report in {}):\n{}",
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
