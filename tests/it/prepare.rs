//! The prepare stage (docs/design-notes.md, "Prepare"): a plan rendered again creates no GPU
//! object, a parameter change only rewrites uniforms, and the pictures are the same whether
//! the passes were prepared afresh or reused.

use crate::common;
use atelier::graph::ParamValue;
use atelier::render::{RenderRequest, Renderer};

fn request() -> RenderRequest {
    RenderRequest {
        width: 96,
        height: 64,
        ..Default::default()
    }
}

#[test]
fn a_second_frame_of_the_same_plan_creates_no_gpu_object() {
    let project = common::project();
    for file in [
        "graphs/watercolor.ron",
        "graphs/oil.ron",
        "graphs/charcoal.ron",
    ] {
        let graph = project.load_graph(file).unwrap();
        let mut renderer = Renderer::new_headless().unwrap();
        let plan = renderer.compile(&project, &graph, &request()).unwrap();
        renderer
            .execute(&project, &graph, &request(), &plan)
            .unwrap();
        let first = renderer.gpu_objects_created();
        assert!(
            first > 20,
            "{file}: the first frame builds its pipelines ({first})"
        );
        for _ in 0..3 {
            renderer
                .execute(&project, &graph, &request(), &plan)
                .unwrap();
        }
        assert_eq!(
            renderer.gpu_objects_created(),
            first,
            "{file}: frames 2–4 of the same plan created GPU objects"
        );
    }
}

#[test]
fn a_parameter_change_reuses_the_prepared_passes_and_renders_what_a_fresh_renderer_does() {
    let project = common::project();
    let graph = project.load_graph("graphs/watercolor.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let before = renderer.render(&project, &graph, &request()).unwrap();
    let created = renderer.gpu_objects_created();
    // The style's edge-darkening slider: the same plan shape, other uniform bytes.
    let mut darker = request();
    darker
        .exposed
        .insert("edge_darkening".to_string(), ParamValue::Number(2.5));
    let after = renderer.render(&project, &graph, &darker).unwrap();
    assert_eq!(
        renderer.gpu_objects_created(),
        created,
        "a slider created GPU objects"
    );
    assert_ne!(before.image.data, after.image.data, "the change shows");
    let fresh = Renderer::new_headless()
        .unwrap()
        .render(&project, &graph, &darker)
        .unwrap();
    assert_eq!(
        after.image.data, fresh.image.data,
        "reused passes render exactly what freshly prepared ones do"
    );
}
