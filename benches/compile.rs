//! Compile time of synthetic graphs (DESIGN.md §5 must stay linear in the node count).
//!
//! `cargo bench --bench compile` prints the median of repeated compiles at 1 000 and 10 000
//! nodes; `docs/performance.md` records its output.

use atelier::compile::{Request, compile};
use atelier::graph::{Graph, Node, ParamValue, SocketRef};
use atelier::project::Project;
use std::time::Instant;

/// A scene feeding a long chain of blurs and blends (every fifth node blends the chain with
/// a branch three nodes back), ending in an output.
fn synthetic(n: usize) -> Graph {
    let mut g = Graph::new(format!("synthetic {n}"));
    g.nodes.insert("scene".into(), Node::new("scene"));
    let id = |i: usize| format!("n{i:06}");
    let mut prev = SocketRef::new("scene", "color");
    for i in 0..n.saturating_sub(2) {
        if i % 5 == 4 && i >= 3 {
            let mut node = Node::new("blend");
            node.params.insert("factor".into(), ParamValue::Number(0.5));
            g.nodes.insert(id(i), node);
            g.connect(prev.clone(), SocketRef::new(id(i), "base"));
            g.connect(
                SocketRef::new(id(i - 3), "color"),
                SocketRef::new(id(i), "layer"),
            );
        } else {
            let mut node = Node::new("gaussian_blur");
            node.params
                .insert("sigma".into(), ParamValue::Number(1.0 + (i % 7) as f64));
            g.nodes.insert(id(i), node);
            g.connect(prev.clone(), SocketRef::new(id(i), "color"));
        }
        prev = SocketRef::new(id(i), "color");
    }
    g.nodes.insert("out".into(), Node::new("output"));
    g.connect(prev, SocketRef::new("out", "color"));
    g
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let project = match Project::open(root) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    println!("| nodes | passes | median compile (ms) | min (ms) | per node (µs) |");
    println!("|---:|---:|---:|---:|---:|");
    for n in [1_000usize, 2_000, 5_000, 10_000, 20_000] {
        let graph = synthetic(n);
        let request = Request::default();
        let mut times = Vec::new();
        let mut passes = 0;
        let runs = if n > 5_000 { 21 } else { 51 };
        for _ in 0..runs {
            let t = Instant::now();
            let plan = match compile(&graph, &project.registry, &request) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("error: synthetic graph failed to compile: {e}");
                    std::process::exit(1);
                }
            };
            times.push(t.elapsed().as_secs_f64() * 1e3);
            passes = plan.passes.len();
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        println!(
            "| {n} | {passes} | {median:.2} | {:.2} | {:.2} |",
            times[0],
            median * 1e3 / n as f64
        );
    }
}
