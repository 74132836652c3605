//! The compiler: ordering, errors, culling, pass-through, target reuse and tiers. No GPU.

use crate::common;

use atelier::compile::{CompileError, PassOp, Request, Tier, compile};
use atelier::graph::SocketRef;
use atelier::registry::TargetFormat;
use common::{graph, project};

const CHAIN: &str = r#"Graph(
    format: 1,
    name: "chain",
    nodes: {
        "scene": (kind: "scene"),
        "blur_a": (kind: "gaussian_blur", params: {"sigma": 2.0}),
        "blur_b": (kind: "gaussian_blur", params: {"sigma": 3.0}),
        "blur_c": (kind: "gaussian_blur", params: {"sigma": 4.0}),
        "blur_d": (kind: "gaussian_blur", params: {"sigma": 5.0}),
        "out": (kind: "output"),
    },
    links: [
        ("scene.color", "blur_a.color"),
        ("blur_a.color", "blur_b.color"),
        ("blur_b.color", "blur_c.color"),
        ("blur_c.color", "blur_d.color"),
        ("blur_d.color", "out.color"),
    ],
)"#;

fn labels(plan: &atelier::compile::Plan) -> Vec<String> {
    plan.passes.iter().map(|p| p.label()).collect()
}

fn errors(text: &str, request: &Request) -> Vec<CompileError> {
    let p = project();
    match compile(&graph(text), &p.registry, request) {
        Ok(plan) => panic!("expected errors, got a plan:\n{}", plan.describe()),
        Err(e) => e.0,
    }
}

#[test]
fn order_is_topological_and_deterministic() {
    let p = project();
    // Two independent branches: ties are broken by node id, so `a_*` comes before `b_*`.
    let text = r#"Graph(format: 1, nodes: {
        "scene": (kind: "scene"),
        "b_blur": (kind: "gaussian_blur"),
        "a_blur": (kind: "gaussian_blur"),
        "mix": (kind: "blend", params: {"factor": 0.5}),
        "out": (kind: "output"),
    }, links: [
        ("scene.color", "b_blur.color"), ("scene.color", "a_blur.color"),
        ("a_blur.color", "mix.base"), ("b_blur.color", "mix.layer"),
        ("mix.color", "out.color"),
    ])"#;
    let first = compile(&graph(text), &p.registry, &Request::default()).unwrap();
    assert_eq!(
        labels(&first),
        [
            "scene/surface",
            "a_blur/horizontal",
            "a_blur/vertical",
            "b_blur/horizontal",
            "b_blur/vertical",
            "mix"
        ]
    );
    for _ in 0..5 {
        let again = compile(&graph(text), &p.registry, &Request::default()).unwrap();
        assert_eq!(again, first, "the same graph must compile to the same plan");
    }
}

#[test]
fn cycle_is_an_error_that_names_the_cycle() {
    let direct = r#"Graph(format: 1, nodes: {
        "a": (kind: "gaussian_blur"), "b": (kind: "gaussian_blur"), "out": (kind: "output"),
    }, links: [("a.color", "b.color"), ("b.color", "a.color"), ("b.color", "out.color")])"#;
    let e = errors(direct, &Request::default());
    assert_eq!(e.len(), 1);
    assert_eq!(e[0].to_string(), "cycle in the graph: a → b → a");

    let long = r#"Graph(format: 1, nodes: {
        "scene": (kind: "scene"),
        "n1": (kind: "blend"), "n2": (kind: "gaussian_blur"), "n3": (kind: "gaussian_blur"),
        "n4": (kind: "gaussian_blur"), "out": (kind: "output"),
    }, links: [
        ("scene.color", "n1.base"), ("n4.color", "n1.layer"), ("n1.color", "n2.color"),
        ("n2.color", "n3.color"), ("n3.color", "n4.color"), ("n4.color", "out.color"),
    ])"#;
    let e = errors(long, &Request::default());
    assert_eq!(
        e[0].to_string(),
        "cycle in the graph: n1 → n2 → n3 → n4 → n1"
    );
}

#[test]
fn type_mismatch_names_both_sockets_and_types() {
    let text = r#"Graph(format: 1, nodes: {
        "scene": (kind: "scene"), "blur": (kind: "gaussian_blur"), "out": (kind: "output"),
    }, links: [("scene.depth", "blur.color"), ("blur.color", "out.color")])"#;
    let e = errors(text, &Request::default());
    assert_eq!(
        e[0].to_string(),
        "type mismatch: `scene.depth` is Depth but `blur.color` takes Color; connect sockets of the same type"
    );
}

#[test]
fn unknown_kind_and_socket_are_named() {
    let text = r#"Graph(format: 1, nodes: {
        "scene": (kind: "scene"), "x": (kind: "no_such_kind"), "blur": (kind: "gaussian_blur"),
        "out": (kind: "output"),
    }, links: [("scene.colour", "blur.color"), ("blur.color", "out.color")])"#;
    let msgs: Vec<String> = errors(text, &Request::default())
        .iter()
        .map(|e| e.to_string())
        .collect();
    assert!(
        msgs.contains(&"node `x`: unknown node kind `no_such_kind`".to_string()),
        "{msgs:?}"
    );
    assert!(
        msgs.iter().any(|m| m.starts_with(
            "`scene.colour`: kind `scene` has no output socket `colour`; it has [color, diffuse"
        )),
        "{msgs:?}"
    );
}

#[test]
fn missing_required_input_is_an_error() {
    let text = r#"Graph(format: 1, nodes: {
        "mix": (kind: "blend", params: {"factor": 0.5}), "scene": (kind: "scene"), "out": (kind: "output"),
    }, links: [("scene.color", "mix.base"), ("mix.color", "out.color")])"#;
    let e = errors(text, &Request::default());
    assert_eq!(
        e[0].to_string(),
        "node `mix`: required input `layer` of kind `blend` is not connected"
    );
}

#[test]
fn target_request_culls_everything_else() {
    let p = project();
    let request = Request {
        outputs: vec![SocketRef::new("scene", "depth")],
        ..Request::default()
    };
    let plan = compile(&graph(CHAIN), &p.registry, &request).unwrap();
    assert_eq!(labels(&plan), ["scene/surface"]);
    assert_eq!(plan.culled, ["blur_a", "blur_b", "blur_c", "blur_d"]);
    // Only the depth attachment is written.
    let writes: Vec<&str> = plan.passes[0]
        .writes
        .iter()
        .map(|w| w.name.as_str())
        .collect();
    assert_eq!(writes, ["depth"]);
    assert_eq!(plan.outputs[0].source, "scene.depth");
}

#[test]
fn control_pass_runs_only_when_a_control_map_is_needed() {
    let p = project();
    let colour = compile(&graph(CHAIN), &p.registry, &Request::default()).unwrap();
    assert!(!labels(&colour).contains(&"scene/control".to_string()));
    let request = Request {
        outputs: vec![SocketRef::new("scene", "edge_ctrl")],
        ..Request::default()
    };
    let ctrl = compile(&graph(CHAIN), &p.registry, &request).unwrap();
    assert_eq!(labels(&ctrl), ["scene/control"]);
}

#[test]
fn muted_node_passes_its_input_through_without_a_pass() {
    let p = project();
    let muted = CHAIN.replace(
        r#""blur_b": (kind: "gaussian_blur", params: {"sigma": 3.0}),"#,
        r#""blur_b": (kind: "gaussian_blur", params: {"sigma": 3.0}, muted: true),"#,
    );
    let plan = compile(&graph(&muted), &p.registry, &Request::default()).unwrap();
    assert!(!labels(&plan).iter().any(|l| l.starts_with("blur_b")));
    assert_eq!(plan.elided.len(), 1);
    assert_eq!(plan.elided[0].node, "blur_b");
    assert_eq!(plan.elided[0].reason, "muted");
    // blur_c reads blur_a's output directly.
    let c = plan
        .passes
        .iter()
        .find(|p| p.label() == "blur_c/horizontal")
        .unwrap();
    let read = c.reads[0].resource.unwrap();
    assert_eq!(plan.resources[read].name, "blur_a.color");
}

#[test]
fn identity_parameters_elide_the_node() {
    let p = project();
    let text = CHAIN.replace(r#"params: {"sigma": 4.0}"#, r#"params: {"sigma": 0.0}"#);
    let plan = compile(&graph(&text), &p.registry, &Request::default()).unwrap();
    assert!(!labels(&plan).iter().any(|l| l.starts_with("blur_c")));
    assert_eq!(plan.elided[0].node, "blur_c");
    assert_eq!(plan.elided[0].reason, "identity: sigma == 0");
}

#[test]
fn targets_with_disjoint_lifetimes_share_textures() {
    let p = project();
    let plan = compile(&graph(CHAIN), &p.registry, &Request::default()).unwrap();
    // scene colour + z-buffer + 4 × (internal + output) = 10 versions of targets.
    assert_eq!(plan.resources.len(), 10);
    let colour_slots = plan
        .slots
        .iter()
        .filter(|s| s.format == TargetFormat::Rgba16Float)
        .count();
    // A ping-pong pair: every blur reads one texture and writes the other.
    assert_eq!(colour_slots, 2, "{}", plan.describe());
    assert!(
        plan.memory_bytes * 2 <= plan.memory_bytes_without_reuse,
        "{}",
        plan.describe()
    );
    // No pass writes a texture it reads.
    for pass in &plan.passes {
        for w in &pass.writes {
            for r in pass.reads.iter().filter_map(|r| r.resource) {
                assert_ne!(
                    plan.resources[w.resource].slot,
                    plan.resources[r].slot,
                    "{}",
                    pass.label()
                );
            }
        }
    }
}

#[test]
fn tier_overrides_change_parameters_scale_and_precision() {
    let p = project();
    let blur = p.registry.get("gaussian_blur").unwrap();
    let layout = blur
        .shader
        .as_ref()
        .unwrap()
        .reflection
        .uniform
        .clone()
        .unwrap();
    let extent_at = layout
        .fields
        .iter()
        .find(|f| f.param == "extent")
        .unwrap()
        .offset as usize;
    let extent = |plan: &atelier::compile::Plan| {
        let pass = plan
            .passes
            .iter()
            .find(|p| p.label() == "blur_a/horizontal")
            .unwrap();
        f32::from_le_bytes(pass.uniform[extent_at..extent_at + 4].try_into().unwrap())
    };
    let at = |tier: Tier| {
        compile(
            &graph(CHAIN),
            &p.registry,
            &Request {
                tier,
                width: 256,
                height: 128,
                ..Request::default()
            },
        )
        .unwrap()
    };
    let (draft, fin, reference) = (at(Tier::Draft), at(Tier::Final), at(Tier::Reference));
    assert_eq!(extent(&draft), 1.5);
    assert_eq!(extent(&fin), 3.0);
    assert_eq!(extent(&reference), 4.0);
    let internal = |plan: &atelier::compile::Plan| {
        plan.resources
            .iter()
            .find(|r| r.name == "blur_a.horizontal#internal")
            .cloned()
            .unwrap()
    };
    assert_eq!((internal(&draft).width, internal(&draft).height), (128, 64));
    assert_eq!((internal(&fin).width, internal(&fin).height), (256, 128));
    assert_eq!(internal(&reference).format, TargetFormat::Rgba32Float);
    assert_eq!(internal(&fin).format, TargetFormat::Rgba16Float);
}

#[test]
fn plans_are_plain_data_with_memory_figures() {
    let p = project();
    let plan = compile(&graph(CHAIN), &p.registry, &Request::default()).unwrap();
    let json = serde_json::to_value(&plan).unwrap();
    for key in [
        "passes",
        "culled",
        "memory_bytes",
        "memory_bytes_without_reuse",
    ] {
        assert!(json.get(key).is_some(), "plan JSON lacks `{key}`");
    }
    assert!(matches!(plan.passes[0].op, PassOp::Scene { .. }));
    assert!(plan.describe().contains("memory"));
}

#[test]
fn bad_sizes_and_parameters_are_refused() {
    let zero = Request {
        width: 0,
        ..Request::default()
    };
    assert!(
        errors(CHAIN, &zero)[0]
            .to_string()
            .contains("size 0x720 is not renderable")
    );
    let nan = CHAIN.replace(r#""sigma": 2.0"#, r#""sigma": NaN"#);
    let e = errors(&nan, &Request::default());
    assert_eq!(
        e[0].to_string(),
        "node `blur_a`: parameter `sigma`: value NaN is not a finite number"
    );
    let unknown = CHAIN.replace(r#""sigma": 2.0"#, r#""radius": 2.0"#);
    let e = errors(&unknown, &Request::default());
    assert_eq!(
        e[0].to_string(),
        "node `blur_a`: kind `gaussian_blur` has no parameter `radius`"
    );
}
