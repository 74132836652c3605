//! Property tests (proptest): the graph loader and compiler, and the glTF importer, never
//! panic on arbitrary input, and a compile that succeeds always yields a valid plan.
//!
//! The default run is short (CI). The long fuzz:
//! `PROPTEST_CASES=200000 cargo test --release --test fuzz` (failures are minimised and
//! saved under `proptest-regressions/`, which should be committed).

use crate::common;

use atelier::compile::{Plan, Request, Tier, compile};
use atelier::graph::{Graph, Node, ParamValue, SocketRef};
use proptest::prelude::*;
use std::sync::OnceLock;

fn project() -> &'static atelier::project::Project {
    static P: OnceLock<atelier::project::Project> = OnceLock::new();
    P.get_or_init(common::project)
}

const KINDS: &[&str] = &[
    "scene",
    "output",
    "blend",
    "gaussian_blur",
    "channel_swizzle",
    "constant",
    "image",
    "nope",
];
const SOCKETS: &[&str] = &[
    "color",
    "depth",
    "base",
    "layer",
    "mask",
    "edge_ctrl",
    "horizontal",
    "nope",
];
const PARAMS: &[&str] = &[
    "sigma", "extent", "factor", "mode", "red", "value", "ambient", "path", "nope",
];

fn value() -> impl Strategy<Value = ParamValue> {
    prop_oneof![
        any::<bool>().prop_map(ParamValue::Bool),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(-1e300),
            -100.0..100.0f64,
            Just(0.0)
        ]
        .prop_map(ParamValue::Number),
        proptest::collection::vec(-10.0..10.0f64, 0..5).prop_map(ParamValue::Vector),
        "[a-z./]{0,8}".prop_map(ParamValue::Text),
    ]
}

fn graph() -> impl Strategy<Value = Graph> {
    let node = (
        0..KINDS.len(),
        proptest::collection::vec((0..PARAMS.len(), value()), 0..3),
        any::<bool>(),
    );
    (
        proptest::collection::vec(node, 0..10),
        proptest::collection::vec(
            (0..10usize, 0..SOCKETS.len(), 0..10usize, 0..SOCKETS.len()),
            0..16,
        ),
    )
        .prop_map(|(nodes, links)| {
            let mut g = Graph::new("fuzz");
            let n = nodes.len();
            for (i, (k, params, muted)) in nodes.into_iter().enumerate() {
                let mut node = Node::new(KINDS[k]);
                node.muted = muted && i % 3 == 0;
                for (p, v) in params {
                    node.params.insert(PARAMS[p].to_string(), v);
                }
                g.nodes.insert(format!("n{i}"), node);
            }
            for (a, sa, b, sb) in links {
                // Mostly links between existing nodes, sometimes to missing ones.
                let from = if n > 0 { a % (n + 1) } else { a };
                let to = if n > 0 { b % (n + 1) } else { b };
                g.connect(
                    SocketRef::new(format!("n{from}"), SOCKETS[sa]),
                    SocketRef::new(format!("n{to}"), SOCKETS[sb]),
                );
            }
            g
        })
}

/// What "a valid plan" means: passes read only what earlier passes wrote, never write what
/// they read, and every requested output exists.
fn check_plan(plan: &Plan) {
    for (i, p) in plan.passes.iter().enumerate() {
        for r in p.reads.iter().filter_map(|r| r.resource) {
            let res = &plan.resources[r];
            assert!(
                res.first_pass < i,
                "pass {i} reads `{}` written at {}",
                res.name,
                res.first_pass
            );
            assert!(
                res.last_pass >= i,
                "`{}` freed before pass {i} reads it",
                res.name
            );
            for w in &p.writes {
                assert_ne!(
                    plan.resources[w.resource].slot, res.slot,
                    "pass {i} writes the texture it reads"
                );
            }
        }
        for w in &p.writes {
            assert_eq!(plan.resources[w.resource].first_pass, i);
        }
    }
    for o in &plan.outputs {
        assert!(o.resource < plan.resources.len());
        assert_eq!(plan.resources[o.resource].last_pass, plan.passes.len());
    }
    // Two resources alive at the same time never share a texture.
    for (a, ra) in plan.resources.iter().enumerate() {
        for rb in &plan.resources[a + 1..] {
            let overlap = ra.first_pass <= rb.last_pass && rb.first_pass <= ra.last_pass;
            assert!(
                !(overlap && ra.slot == rb.slot),
                "`{}` and `{}` share slot {} while both alive",
                ra.name,
                rb.name,
                ra.slot
            );
        }
    }
}

proptest! {
    #[test]
    fn compiler_never_panics_and_plans_are_valid(g in graph(), tier in 0..4usize, w in 0..3000u32, h in 1..100u32) {
        let request = Request { tier: Tier::ALL[tier], width: w, height: h, ..Request::default() };
        if let Ok(plan) = compile(&g, &project().registry, &request) {
            check_plan(&plan);
        }
        // The saved form of any graph loads back to the same graph.
        let text = atelier::graph::to_ron_string(&g).unwrap();
        let back = atelier::graph::from_ron_str(&text, "fuzz.ron");
        if g.nodes.values().all(|n| n.params.values().all(|v| !matches!(v, ParamValue::Number(x) if x.is_nan()))) {
            prop_assert_eq!(back.unwrap(), g);
        }
    }

    #[test]
    fn graph_loader_never_panics(edits in proptest::collection::vec((0..2000usize, any::<u8>(), 0..3u8), 1..8)) {
        let mut bytes = std::fs::read(common::root().join("graphs/soft_glow.ron")).unwrap();
        for (at, byte, op) in edits {
            let at = at % (bytes.len() + 1);
            match op {
                0 => bytes.insert(at, byte),
                1 if at < bytes.len() => { bytes.remove(at); }
                _ if at < bytes.len() => bytes[at] = byte,
                _ => {}
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(g) = atelier::graph::from_ron_str(&text, "mutated.ron") {
            let _ = compile(&g, &project().registry, &Request::default());
        }
    }

    #[test]
    fn gltf_import_never_panics(
        field in 0..8usize,
        index in 0..40usize,
        number in prop_oneof![Just(0i64), Just(-1), Just(1 << 40), 0..100_000i64],
        cut in proptest::option::of(0..200_000usize),
    ) {
        let mut doc: serde_json::Value = serde_json::from_str(&atelier::scene::generate::still_life_gltf()).unwrap();
        let targets = [
            ("accessors", "count"), ("accessors", "byteOffset"), ("accessors", "componentType"),
            ("bufferViews", "byteOffset"), ("bufferViews", "byteLength"), ("bufferViews", "byteStride"),
            ("meshes", "mesh"), ("nodes", "mesh"),
        ];
        let (array, key) = targets[field];
        if let Some(items) = doc[array].as_array_mut() {
            let n = items.len();
            if n > 0 {
                items[index % n][key] = serde_json::json!(number);
            }
        }
        let mut bytes = serde_json::to_vec(&doc).unwrap();
        if let Some(c) = cut {
            bytes.truncate(c % (bytes.len() + 1));
        }
        let _ = atelier::scene::load_from_bytes(&bytes, std::path::Path::new("."), "fuzz.gltf");
    }
}

/// Well-formed random DAGs of colour nodes: they must compile (or fail only because a muted
/// source has nothing to pass through), and the plan must be valid.
fn dag() -> impl Strategy<Value = (Graph, Option<usize>)> {
    (
        proptest::collection::vec(
            (0..4usize, 0..100usize, 0..100usize, any::<bool>(), 0..3u8),
            1..24,
        ),
        proptest::option::of(0..24usize),
    )
        .prop_map(|(nodes, target)| {
            let mut g = Graph::new("dag");
            g.scene = "../assets/scenes/still_life.gltf".into();
            let kinds = ["constant", "gaussian_blur", "blend", "channel_swizzle"];
            for (i, (k, a, b, muted, sigma)) in nodes.iter().enumerate() {
                let kind = if i == 0 { "constant" } else { kinds[*k] };
                let mut node = Node::new(kind);
                node.muted = *muted && i % 4 == 1;
                if kind == "gaussian_blur" {
                    node.params
                        .insert("sigma".into(), ParamValue::Number(f64::from(*sigma)));
                }
                let id = format!("n{i:02}");
                g.nodes.insert(id.clone(), node);
                let src = |x: usize| SocketRef::new(format!("n{:02}", x % i.max(1)), "color");
                match kind {
                    "gaussian_blur" | "channel_swizzle" => {
                        g.connect(src(*a), SocketRef::new(id.clone(), "color"))
                    }
                    "blend" => {
                        g.connect(src(*a), SocketRef::new(id.clone(), "base"));
                        g.connect(src(*b), SocketRef::new(id.clone(), "layer"));
                    }
                    _ => {}
                }
            }
            let last = format!("n{:02}", nodes.len() - 1);
            g.nodes.insert("out".into(), Node::new("output"));
            g.connect(
                SocketRef::new(last, "color"),
                SocketRef::new("out", "color"),
            );
            (g, target.map(|t| t % nodes.len()))
        })
}

proptest! {
    #[test]
    fn valid_graphs_compile_to_valid_plans((g, target) in dag(), tier in 0..4usize) {
        let request = Request {
            tier: Tier::ALL[tier],
            width: 64,
            height: 32,
            outputs: target.map(|t| vec![SocketRef::new(format!("n{t:02}"), "color")]).unwrap_or_default(),
            ..Request::default()
        };
        match compile(&g, &project().registry, &request) {
            Ok(plan) => {
                check_plan(&plan);
                // Culling: every pass belongs to a node upstream of the request.
                prop_assert!(plan.passes.len() <= 2 * g.nodes.len());
            }
            Err(e) => {
                for err in &e.0 {
                    prop_assert!(
                        matches!(err, atelier::compile::CompileError::NoBypass { .. }),
                        "unexpected error for a well-formed graph: {err}"
                    );
                }
            }
        }
    }
}
