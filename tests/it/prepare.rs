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
            let stats = renderer
                .execute(&project, &graph, &request(), &plan)
                .unwrap();
            assert!(
                stats.encode_ms > 0.0 && stats.encode_ms < stats.total_ms,
                "{file}: recording and submitting ({} ms) is part of the frame ({} ms)",
                stats.encode_ms,
                stats.total_ms
            );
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

#[test]
fn bench_reports_encode_time_throughput_and_the_bandwidth_floor() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
        .current_dir(common::root())
        .args([
            "bench",
            "graphs/soft_glow.ron",
            "--size",
            "64x32",
            "--frames",
            "4",
            "--warmup",
            "1",
            "--bandwidth",
            "3350",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let encode = report["encode"]["median_ms"].as_f64().unwrap();
    let frame = report["frame"]["median_ms"].as_f64().unwrap();
    assert!(
        encode > 0.0 && encode < frame,
        "encode {encode} ms, frame {frame} ms"
    );
    let fps = report["throughput"]["fps"].as_f64().unwrap();
    let wall = report["throughput"]["wall_ms"].as_f64().unwrap();
    assert!(
        (fps - 4.0 / (wall / 1e3)).abs() < 1e-6 * fps,
        "{fps} fps over {wall} ms"
    );
    // The floor, from the plan's targets: each pass reads and writes whole targets.
    let project = common::project();
    let graph = project.load_graph("graphs/soft_glow.ron").unwrap();
    let request = atelier::render::RenderRequest {
        width: 64,
        height: 32,
        ..Default::default()
    };
    let plan = Renderer::new_headless()
        .unwrap()
        .compile(&project, &graph, &request)
        .unwrap();
    let texel_bytes = |r: usize| {
        let res = &plan.resources[r];
        u64::from(res.width) * u64::from(res.height) * res.format.bytes_per_pixel()
    };
    // A scene pass also writes and tests its depth buffer.
    let expected: u64 = plan
        .passes
        .iter()
        .map(|p| {
            let reads: u64 = p
                .reads
                .iter()
                .filter_map(|r| r.resource)
                .map(texel_bytes)
                .sum();
            let writes: u64 = p.writes.iter().map(|w| texel_bytes(w.resource)).sum();
            let depth = match p.op {
                atelier::compile::PassOp::Scene { zbuffer, .. } => 2 * texel_bytes(zbuffer),
                _ => 0,
            };
            reads + writes + depth
        })
        .sum();
    assert_eq!(report["traffic_bytes"].as_u64().unwrap(), expected);
    let floor = report["bandwidth_floor"]["floor_ms"].as_f64().unwrap();
    let want = expected as f64 / 3350e9 * 1e3;
    assert!(
        (floor - want).abs() <= 1e-9 * want.max(1e-12),
        "{floor} vs {want}"
    );
    // A bandwidth that is no number is a bad argument.
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
        .current_dir(common::root())
        .args(["bench", "graphs/soft_glow.ron", "--bandwidth=-3"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("memory bandwidth in GB/s"),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
}
