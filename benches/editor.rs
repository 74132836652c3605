//! Frame time of the editor's UI with 50 and 500 nodes (issue: a 500-node graph stays
//! interactive, goal ≤ 3× the 50-node frame). `cargo bench --bench editor` prints the median
//! UI frame (layout, canvas, inspector, tessellation; the graph itself renders once up front,
//! thumbnails off) on the adapter it names; `docs/editor.md` records its output.

use atelier::editor::{EditorApp, EditorOptions};
use atelier::graph::{Graph, Node, SocketRef};
use egui_kittest::Harness;
use std::path::PathBuf;
use std::time::Instant;

/// A scene feeding parallel chains of blurs, blended pairwise into one output.
fn synthetic(n: usize, scene: &str) -> Graph {
    let mut g = Graph::new(format!("synthetic {n}"));
    g.scene = scene.to_string();
    g.nodes.insert("scene".into(), Node::new("scene"));
    g.nodes.insert("out".into(), Node::new("output"));
    let chains = 10;
    let per_chain = (n.saturating_sub(2 + chains)) / chains;
    let mut ends = Vec::new();
    for c in 0..chains {
        let mut prev = SocketRef::new("scene", "color");
        for i in 0..per_chain {
            let id = format!("c{c}_{i}");
            let mut node = Node::new("gaussian_blur");
            node.pos = (i as f32 * 300.0, c as f32 * 300.0);
            g.nodes.insert(id.clone(), node);
            g.connect(prev, SocketRef::new(id.clone(), "color"));
            prev = SocketRef::new(id, "color");
        }
        ends.push(prev);
    }
    let mut acc = ends[0].clone();
    for (k, e) in ends.iter().enumerate().skip(1) {
        let id = format!("mix{k}");
        g.nodes.insert(id.clone(), Node::new("blend"));
        g.connect(acc, SocketRef::new(id.clone(), "base"));
        g.connect(e.clone(), SocketRef::new(id.clone(), "layer"));
        acc = SocketRef::new(id, "color");
    }
    g.connect(acc, SocketRef::new("out", "color"));
    g
}

fn median_frame_ms(n: usize) -> Frames {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = root.join("assets/scenes/still_life.gltf");
    let graph = synthetic(n, &scene.display().to_string());
    let nodes = graph.nodes.len();
    let path = dir.path().join("synthetic.ron");
    atelier::graph::save(&graph, &path).expect("saved");
    let mut options = EditorOptions::new(&root, &path);
    options.size = (64, 36);
    options.recovery_dir = None;
    let mut h = Harness::builder()
        .with_size([1600.0, 900.0])
        .with_max_steps(64)
        .wgpu_setup(atelier::editor::wgpu_setup())
        .build_eframe(move |cc| {
            let state = cc.wgpu_render_state.as_ref().expect("wgpu render state");
            let mut app = EditorApp::new(state, options).expect("editor opens");
            app.set_thumbnails(false);
            app
        });
    let _ = h.try_run();
    let adapter = h.state().renderer().context().adapter_name();
    let measure = |h: &mut Harness<EditorApp>| {
        for _ in 0..5 {
            h.step();
        }
        let mut times = Vec::new();
        for i in 0..60 {
            // The pointer moves over the canvas every frame, as when an artist works in it.
            h.hover_at(egui::pos2(500.0 + (i % 20) as f32 * 20.0, 400.0));
            let t = Instant::now();
            h.step();
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        (times[times.len() / 2], h.state().canvas().present_count())
    };
    // Working view: 1:1 zoom on the first columns, the same area for every graph size.
    h.state_mut()
        .canvas_mut()
        .look_at(egui::pos2(600.0, 700.0), 1.0);
    let (working, drawn) = measure(&mut h);
    // The whole graph in view.
    let whole_graph = graph_of(&h);
    h.state_mut().canvas_mut().fit(&whole_graph);
    let (whole, _) = measure(&mut h);
    Frames {
        nodes,
        working,
        drawn,
        whole,
        adapter,
    }
}

fn graph_of(h: &Harness<EditorApp>) -> Graph {
    h.state().doc().graph().clone()
}

struct Frames {
    nodes: usize,
    working: f64,
    drawn: usize,
    whole: f64,
    adapter: String,
}

fn main() {
    let small = median_frame_ms(50);
    let large = median_frame_ms(500);
    println!("editor UI frame, median of 60 ({}):", small.adapter);
    for f in [&small, &large] {
        println!(
            "  {:>4} nodes: working view (1:1) {:.2} ms with {} nodes in the widget; whole graph {:.2} ms",
            f.nodes, f.working, f.drawn, f.whole
        );
    }
    let ratio = large.working / small.working;
    let verdict = if ratio <= 3.0 { "met" } else { "missed" };
    println!("  working view 500/50: {ratio:.2}x (goal <= 3x: {verdict})");
    println!(
        "  whole graph in view 500/50: {:.2}x (every node on screen)",
        large.whole / small.whole
    );
}
