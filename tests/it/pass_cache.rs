//! The pass cache (`Renderer::set_pass_cache`): between two renders, only the passes whose
//! inputs, parameters, scene or size changed run again, and the pictures are exactly what a
//! renderer without the cache makes. Which passes must run is worked out here from the plan's
//! reads, independently of the cache's keys.

use crate::common;
use atelier::compile::Plan;
use atelier::graph::ParamValue;
use atelier::project::LoadedGraph;
use atelier::render::{PASS_CACHE_BUDGET, RenderRequest, Rendered, Renderer};
use std::collections::BTreeSet;

fn request() -> RenderRequest {
    RenderRequest {
        width: 96,
        height: 54,
        ..Default::default()
    }
}

fn cached_renderer() -> Renderer {
    let mut r = Renderer::new_headless().unwrap();
    r.set_pass_cache(Some(PASS_CACHE_BUDGET));
    r
}

/// The labels of the passes that ran.
fn ran(rendered: &Rendered) -> BTreeSet<String> {
    rendered
        .stats
        .passes
        .iter()
        .filter(|p| !p.cached)
        .map(|p| p.label.clone())
        .collect()
}

/// The passes of `node` and every pass that reads, directly or through others, what they
/// write: what a change of one of `node`'s parameters must re-run. Written here from the
/// plan's reads (as `atelier bench --edit` does for its report) rather than taken from the
/// library, so that the test does not check the product against itself.
fn downstream_of(plan: &Plan, node: &str) -> BTreeSet<String> {
    let mut dirty = vec![false; plan.resources.len()];
    let mut labels = BTreeSet::new();
    for pass in &plan.passes {
        let reads_dirty = pass
            .reads
            .iter()
            .any(|r| r.resource.is_some_and(|r| dirty[r]));
        if pass.node == node || reads_dirty {
            for w in &pass.writes {
                dirty[w.resource] = true;
            }
            labels.insert(pass.label());
        }
    }
    labels
}

/// The request with the style's slider `exposed` (the graph's exposed parameter) at `value`.
fn with_slider(exposed: &str, value: f64) -> RenderRequest {
    let mut r = request();
    r.exposed
        .insert(exposed.to_string(), ParamValue::Number(value));
    r
}

fn uncached(graph: &LoadedGraph, request: &RenderRequest) -> Rendered {
    Renderer::new_headless()
        .unwrap()
        .render(&common::project(), graph, request)
        .unwrap()
}

#[test]
fn an_unchanged_frame_runs_nothing_and_an_edit_runs_only_what_is_downstream() {
    let project = common::project();
    let graph = project.load_graph("graphs/watercolor.ron").unwrap();
    let mut renderer = cached_renderer();
    let first = renderer.render(&project, &graph, &request()).unwrap();
    let all: BTreeSet<String> = first.plan.passes.iter().map(|p| p.label()).collect();
    assert_eq!(ran(&first), all, "the first frame runs every pass");
    assert!(first.plan.targets_kept, "a small plan keeps every target");
    let again = renderer.render(&project, &graph, &request()).unwrap();
    assert_eq!(ran(&again), BTreeSet::new(), "nothing changed, nothing ran");
    assert!(again.image.data == first.image.data);
    // Sliders on the last node, on one in the middle and on the first (the paper).
    for (node, slider, value) in [
        ("lighting", "substrate_shading", 0.8),
        ("darken", "edge_darkening", 2.0),
        ("paper", "substrate_scale", 1.7),
    ] {
        let edited = with_slider(slider, value);
        let after = renderer.render(&project, &graph, &edited).unwrap();
        let expected = downstream_of(&after.plan, node);
        assert!(expected.len() < all.len(), "{node}: {expected:?}");
        assert!(
            after.image.data != first.image.data,
            "{slider}: the change shows"
        );
        assert_eq!(
            ran(&after),
            expected,
            "{slider}: only the passes downstream of `{node}` run"
        );
        assert!(
            after.image.data == uncached(&graph, &edited).image.data,
            "{slider}: the cached render is the uncached one, pixel for pixel"
        );
        // The slider back: the same passes run again and the first picture is back.
        let back = renderer.render(&project, &graph, &request()).unwrap();
        assert_eq!(ran(&back), expected, "{slider} undone");
        assert!(back.image.data == first.image.data, "{slider} undone");
    }
}

#[test]
fn a_moving_camera_reruns_the_scene_but_not_the_paper() {
    let project = common::project();
    let graph = project.load_graph("graphs/watercolor.ron").unwrap();
    let mut renderer = cached_renderer();
    let first = renderer.render(&project, &graph, &request()).unwrap();
    let (camera, _) = renderer.scene_camera(&graph.scene_path().unwrap()).unwrap();
    let mut moved = request();
    let mut c = camera;
    c.world_from_camera = glam::Mat4::from_rotation_y(0.2) * c.world_from_camera;
    moved.camera = Some(c);
    let after = renderer.render(&project, &graph, &moved).unwrap();
    let ran = ran(&after);
    assert!(!ran.contains("paper"), "the paper does not see the camera");
    assert!(ran.contains("scene/surface") && ran.contains("lighting"));
    assert!(after.image.data != first.image.data, "the camera moved");
    assert!(after.image.data == uncached(&graph, &moved).image.data);
}

#[test]
fn a_sequence_makes_the_paper_once_and_poses_every_frame() {
    let project = common::project();
    let graph = project.load_graph("graphs/watercolor.ron").unwrap();
    let mut request = request();
    request.scene = Some(common::root().join("assets/scenes/still_life_animated.gltf"));
    let mut renderer = cached_renderer();
    let mut previous: Option<Vec<f32>> = None;
    for (frame, time) in [0.0f32, 0.5, 1.0].into_iter().enumerate() {
        request.time = time;
        let rendered = renderer.render(&project, &graph, &request).unwrap();
        let ran = ran(&rendered);
        assert_eq!(ran.contains("paper"), frame == 0, "frame {frame}: {ran:?}");
        assert!(ran.contains("scene/surface"), "frame {frame} is posed");
        assert!(
            rendered.image.data == uncached(&graph, &request).image.data,
            "frame {frame} at {time} s"
        );
        if let Some(p) = &previous {
            assert!(&rendered.image.data != p, "frame {frame}: the scene moves");
        }
        previous = Some(rendered.image.data.clone());
    }
}

#[test]
fn without_the_cache_every_pass_runs_every_frame() {
    let project = common::project();
    let graph = project.load_graph("graphs/watercolor.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    renderer.render(&project, &graph, &request()).unwrap();
    let again = renderer.render(&project, &graph, &request()).unwrap();
    assert!(again.stats.passes.iter().all(|p| !p.cached));
    assert!(
        !again.plan.targets_kept,
        "the pooled plan is used as compiled"
    );
}

#[test]
fn muting_a_node_keeps_what_is_upstream_of_it() {
    let project = common::project();
    let graph = project.load_graph("graphs/watercolor.ron").unwrap();
    let mut renderer = cached_renderer();
    renderer.render(&project, &graph, &request()).unwrap();
    // Muting the anti-aliasing changes the plan's shape (one pass fewer).
    let mut muted = graph.clone();
    muted.graph.nodes.get_mut("aa").unwrap().muted = true;
    let after = renderer.render(&project, &muted, &request()).unwrap();
    let ran = ran(&after);
    assert!(!ran.contains("aa"), "{ran:?}");
    assert!(ran.contains("lighting"), "its input changed: {ran:?}");
    for upstream in ["paper", "scene/surface", "filters/vertical", "distortion"] {
        assert!(!ran.contains(upstream), "{upstream} re-ran: {ran:?}");
    }
    assert!(after.image.data == uncached(&muted, &request()).image.data);
}
