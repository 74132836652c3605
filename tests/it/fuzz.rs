//! Property tests (proptest): the graph loader and compiler, and the glTF importer, never
//! panic on arbitrary input, and a compile that succeeds always yields a valid plan.
//!
//! The default run is short (CI: proptest's 256 cases per property). The long fuzz sets the
//! number of cases through the environment, which [`config`] keeps (docs/robustness.md):
//! `PROPTEST_CASES=100000 cargo test --release --test it fuzz::`. Failures are shrunk and
//! saved in `proptest-regressions/it/fuzz.txt` (commit it: every later run replays them).

use crate::common;

use atelier::compile::{Plan, Request, Tier, compile};
use atelier::graph::{Graph, Node, ParamValue, SocketRef};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::OnceLock;

/// proptest's defaults (which read `PROPTEST_CASES` and the other `PROPTEST_*` variables), with
/// regressions saved at the repository's `proptest-regressions/`: the default place, beside the
/// source, would be `tests/proptest-regressions/` for a module of the `tests/it/` binary.
/// cargo runs tests in the package root, so the relative path lands there.
fn config() -> ProptestConfig {
    ProptestConfig::with_failure_persistence(FileFailurePersistence::Direct(
        "proptest-regressions/it/fuzz.txt",
    ))
}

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
    #![proptest_config(config())]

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
    #![proptest_config(config())]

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
                check_culling(&g, &plan, &request.outputs)?;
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

/// How a node of the DAGs above takes part in a frame, written from the descriptors in
/// `nodes/util/` rather than from the compiler: a muted node passes its `bypass` input through
/// (blend: `base`; the one-input kinds: `color`), as does a node whose `identity` holds.
enum Role {
    Runs(&'static [&'static str]),
    PassesThrough(&'static str),
    /// A muted node with no input of its output's type: a request reaching it is an error.
    Stuck,
}

fn role(node: &Node) -> Role {
    let number = |name: &str, default: f64| match node.params.get(name) {
        Some(ParamValue::Number(v)) => *v,
        _ => default,
    };
    let (inputs, through, identity): (&'static [&'static str], _, _) = match node.kind.as_str() {
        // `identity: "sigma == 0"`.
        "gaussian_blur" => (&["color"], Some("color"), number("sigma", 2.0) == 0.0),
        // `identity: "red == 0 && green == 1 && blue == 2 && alpha == 3"` (the defaults).
        "channel_swizzle" => (
            &["color"],
            Some("color"),
            [("red", 0.0), ("green", 1.0), ("blue", 2.0), ("alpha", 3.0)]
                .iter()
                .all(|(c, d)| number(c, *d) == *d),
        ),
        // `identity: "factor == 0"`, `bypass: {"color": "base"}`.
        "blend" => (
            &["base", "layer"],
            Some("base"),
            number("factor", 1.0) == 0.0,
        ),
        _ => (&[], None, false),
    };
    match (node.muted || identity, through) {
        (false, _) => Role::Runs(inputs),
        (true, Some(input)) => Role::PassesThrough(input),
        (true, None) => Role::Stuck,
    }
}

/// Culling against a reachability computed here from the graph's links: the nodes with passes
/// are exactly those the request reaches (through pass-through nodes' bypass inputs only), the
/// elided ones exactly the pass-through nodes on the way, and every other node is culled.
fn check_culling(g: &Graph, plan: &Plan, outputs: &[SocketRef]) -> Result<(), TestCaseError> {
    let source = |node: &str, input: &str| {
        g.links
            .iter()
            .find(|l| l.to().node == node && l.to().socket == input)
            .map(|l| l.from().node.clone())
    };
    let mut stack: Vec<String> = if outputs.is_empty() {
        g.nodes
            .iter()
            .filter(|(_, n)| n.kind == "output")
            .filter_map(|(id, _)| source(id, "color"))
            .collect()
    } else {
        outputs.iter().map(|o| o.node.clone()).collect()
    };
    let (mut runs, mut through) = (BTreeSet::new(), BTreeSet::new());
    while let Some(id) = stack.pop() {
        let Some(node) = g.nodes.get(&id) else {
            continue;
        };
        match role(node) {
            Role::Runs(inputs) => {
                if runs.insert(id.clone()) {
                    stack.extend(inputs.iter().filter_map(|i| source(&id, i)));
                }
            }
            Role::PassesThrough(input) => {
                if through.insert(id.clone()) {
                    stack.extend(source(&id, input));
                }
            }
            Role::Stuck => prop_assert!(false, "muted `{id}` has no bypass, yet the plan compiled"),
        }
    }
    let with_passes: BTreeSet<String> = plan.passes.iter().map(|p| p.node.clone()).collect();
    prop_assert_eq!(
        &with_passes,
        &runs,
        "nodes with passes vs nodes the request reaches"
    );
    let elided: BTreeSet<String> = plan.elided.iter().map(|e| e.node.clone()).collect();
    prop_assert_eq!(
        &elided,
        &through,
        "elided nodes vs pass-through nodes on the way"
    );
    let culled: BTreeSet<String> = plan.culled.iter().cloned().collect();
    let unreached: BTreeSet<String> = g
        .nodes
        .iter()
        .filter(|(id, n)| n.kind != "output" && !runs.contains(*id) && !through.contains(*id))
        .map(|(id, _)| id.clone())
        .collect();
    prop_assert_eq!(
        &culled,
        &unreached,
        "culled nodes vs nodes the request does not reach"
    );
    Ok(())
}

/// A byte-level edit of a file. Positions wrap around the file's length; `in_structure` picks
/// the position among the bytes outside embedded data (a glTF's base64 buffers would otherwise
/// take nearly every edit).
#[derive(Debug, Clone)]
enum Edit {
    FlipBit {
        at: usize,
        bit: u8,
    },
    Insert {
        at: usize,
        byte: u8,
    },
    Delete {
        at: usize,
        len: usize,
    },
    /// Copies a run of bytes in right after itself.
    Duplicate {
        at: usize,
        len: usize,
    },
}

fn edits() -> impl Strategy<Value = Vec<(Edit, bool)>> {
    let edit = prop_oneof![
        (any::<usize>(), 0..8u8).prop_map(|(at, bit)| Edit::FlipBit { at, bit }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Edit::Insert { at, byte }),
        (any::<usize>(), 1..64usize).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), 1..256usize).prop_map(|(at, len)| Edit::Duplicate { at, len }),
    ];
    proptest::collection::vec((edit, any::<bool>()), 1..6)
}

fn mutate(original: &[u8], structure: &[usize], edits: &[(Edit, bool)]) -> Vec<u8> {
    let mut bytes = original.to_vec();
    for (edit, in_structure) in edits {
        // An index in 0..n (n > 0).
        let place = |at: usize, n: usize| {
            let at = match structure.len() {
                len if *in_structure && len > 0 => structure[at % len],
                _ => at,
            };
            at % n
        };
        let n = bytes.len();
        match *edit {
            Edit::FlipBit { at, bit } if n > 0 => bytes[place(at, n)] ^= 1 << bit,
            Edit::Insert { at, byte } => bytes.insert(place(at, n + 1), byte),
            Edit::Delete { at, len } if n > 0 => {
                let start = place(at, n);
                bytes.drain(start..(start + len).min(n));
            }
            Edit::Duplicate { at, len } if n > 0 => {
                let start = place(at, n);
                let run = bytes[start..(start + len).min(n)].to_vec();
                let end = start + run.len();
                bytes.splice(end..end, run);
            }
            _ => {}
        }
    }
    bytes
}

/// A shipped file to mutate, with the positions of its bytes outside embedded data.
struct Shipped {
    name: String,
    bytes: Vec<u8>,
    structure: Vec<usize>,
}

/// Positions outside `"data:…"` strings (each string's first bytes are kept: the scheme and
/// media type are structure too).
fn outside_data_uris(bytes: &[u8]) -> Vec<usize> {
    let mut keep = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i..].starts_with(b"\"data:") {
            let end = bytes[i + 1..]
                .iter()
                .position(|b| *b == b'"')
                .map_or(bytes.len(), |p| i + 1 + p);
            keep.extend(i..(i + 40).min(end));
            i = end;
        } else {
            keep.push(i);
            i += 1;
        }
    }
    keep
}

/// The glTF JSON in a binary container (GLB: 12-byte header, one JSON chunk padded with spaces;
/// the buffers stay data URIs, so no BIN chunk), so that the GLB header and chunk lengths are
/// mutated too.
fn glb_of(json: &[u8]) -> Vec<u8> {
    let mut chunk = json.to_vec();
    while !chunk.len().is_multiple_of(4) {
        chunk.push(b' ');
    }
    let total = u32::try_from(12 + 8 + chunk.len()).unwrap();
    let mut glb = Vec::new();
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&total.to_le_bytes());
    glb.extend_from_slice(&u32::try_from(chunk.len()).unwrap().to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(&chunk);
    glb
}

/// Every graph in `graphs/`, every glTF in `assets/scenes/` and a GLB made of the still life.
fn shipped(folder: &str, extension: &str) -> &'static [Shipped] {
    static FILES: OnceLock<BTreeMap<(String, String), Vec<Shipped>>> = OnceLock::new();
    let all = FILES.get_or_init(|| {
        let mut all = BTreeMap::new();
        for (folder, extension) in [("graphs", "ron"), ("assets/scenes", "gltf")] {
            let mut files: Vec<Shipped> = std::fs::read_dir(common::root().join(folder))
                .unwrap()
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == extension))
                .map(|p| {
                    let bytes = std::fs::read(&p).unwrap();
                    Shipped {
                        name: p.file_name().unwrap().to_string_lossy().into_owned(),
                        structure: outside_data_uris(&bytes),
                        bytes,
                    }
                })
                .collect();
            files.sort_by(|a, b| a.name.cmp(&b.name));
            if extension == "gltf" {
                let still_life =
                    std::fs::read(common::root().join(folder).join("still_life.gltf")).unwrap();
                let glb = glb_of(&still_life);
                files.push(Shipped {
                    name: "still_life.glb".into(),
                    structure: outside_data_uris(&glb),
                    bytes: glb,
                });
            }
            all.insert((folder.to_string(), extension.to_string()), files);
        }
        all
    });
    &all[&(folder.to_string(), extension.to_string())]
}

/// The unmutated files load: the mutations below start from inputs that work, so what they
/// find is the edit's doing.
#[test]
fn shipped_graphs_and_scenes_load_before_mutation() {
    let graphs = shipped("graphs", "ron");
    assert!(graphs.len() >= 5, "{} graphs", graphs.len());
    for f in graphs {
        let text = std::str::from_utf8(&f.bytes).unwrap();
        let g = atelier::graph::from_ron_str(text, &f.name).unwrap();
        let project = project();
        atelier::compile::compile_with(&g, &project.registry, &project.groups, &Request::default())
            .unwrap();
    }
    let scenes = shipped("assets/scenes", "gltf");
    assert!(scenes.iter().any(|f| f.name.ends_with(".glb")));
    let folder = common::root().join("assets/scenes");
    for f in scenes {
        if let Err(e) = atelier::scene::load_from_bytes(&f.bytes, &folder, &f.name) {
            panic!("{}: {e}", f.name);
        }
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_shipped_graphs_never_panic(file in any::<usize>(), edits in edits()) {
        let files = shipped("graphs", "ron");
        let f = &files[file % files.len()];
        let bytes = mutate(&f.bytes, &f.structure, &edits);
        // Through the file reader: non-UTF-8 and NUL bytes are the loader's to refuse.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(&f.name);
        std::fs::write(&path, &bytes).unwrap();
        if let Ok(g) = atelier::graph::load(&path) {
            let _ = compile(&g, &project().registry, &Request::default());
        }
    }

    #[test]
    fn mutated_shipped_scenes_never_panic(file in any::<usize>(), edits in edits()) {
        let files = shipped("assets/scenes", "gltf");
        let f = &files[file % files.len()];
        let bytes = mutate(&f.bytes, &f.structure, &edits);
        let folder = common::root().join("assets/scenes");
        let _ = atelier::scene::load_from_bytes(&bytes, &folder, &f.name);
    }
}
