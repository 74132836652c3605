//! Node groups: file round trips, flattening checked pixel for pixel against graphs flattened
//! by hand, nesting, recursion, the group library and its hot reload, and how plans, targets
//! and errors name nodes inside groups.

use crate::common;

use atelier::compile::{self, Request};
use atelier::graph::{self, Graph, GroupLibrary, SocketRef};
use atelier::project::{LoadedGraph, Project};
use atelier::reload::LiveSession;
use atelier::render::{RenderRequest, Renderer};
use std::collections::BTreeMap;
use std::path::Path;

const W: u32 = 128;
const H: u32 = 96;

fn render(project: &Project, graph: &LoadedGraph, target: Option<&str>) -> Vec<f32> {
    let mut renderer = Renderer::new_headless().unwrap();
    render_with(&mut renderer, project, graph, target)
}

fn render_with(
    renderer: &mut Renderer,
    project: &Project,
    graph: &LoadedGraph,
    target: Option<&str>,
) -> Vec<f32> {
    let request = RenderRequest {
        width: W,
        height: H,
        target: target.map(|t| SocketRef::parse(t).unwrap()),
        ..Default::default()
    };
    let r = renderer.render(project, graph, &request).unwrap();
    assert_eq!(r.image.non_finite_count(), 0);
    r.image.data
}

/// A flattened graph with the group prefix taken off every id, positions cleared: what the
/// hand-flattened graph holds, if flattening is right.
fn without_prefix(flat: &Graph, prefix: &str) -> Graph {
    let strip = |s: &str| s.strip_prefix(prefix).unwrap_or(s).to_string();
    let mut g = flat.clone();
    g.nodes = flat
        .nodes
        .iter()
        .map(|(id, n)| {
            let mut n = n.clone();
            n.pos = (0.0, 0.0);
            (strip(id), n)
        })
        .collect();
    g.links = flat
        .links
        .iter()
        .map(|l| {
            graph::Link(
                SocketRef::new(strip(&l.0.node), &l.0.socket),
                SocketRef::new(strip(&l.1.node), &l.1.socket),
            )
        })
        .collect();
    g.links.sort();
    for e in g.exposed.values_mut() {
        e.node = strip(&e.node);
        e.also = e.also.iter().map(|a| strip(a)).collect();
    }
    g
}

fn cleared_positions(g: &Graph) -> Graph {
    let mut g = g.clone();
    for n in g.nodes.values_mut() {
        n.pos = (0.0, 0.0);
    }
    g
}

#[test]
fn the_oil_graphs_share_the_library_stroke_flow_group() {
    let project = common::project();
    assert!(
        project.groups.errors.is_empty(),
        "{:?}",
        project.groups.errors
    );
    let kind = "group:stroke_flow";
    for g in ["graphs/oil.ron", "graphs/oil_kuwahara.ron"] {
        let loaded = project.load_graph(g).unwrap();
        assert!(
            loaded.graph.nodes.values().any(|n| n.kind == kind),
            "{g} uses {kind}"
        );
    }
}

#[test]
fn flattening_a_shipped_graph_gives_the_hand_flattened_graph_pixel_for_pixel() {
    let project = common::project();
    for (grouped, by_hand) in [
        ("graphs/oil.ron", "tests/data/groups/oil_flat.ron"),
        (
            "graphs/oil_kuwahara.ron",
            "tests/data/groups/oil_kuwahara_flat.ron",
        ),
    ] {
        let grouped = project.load_graph(grouped).unwrap();
        // Read from tests/data, placed beside the shipped graphs (their scene and paper
        // paths are relative to graphs/).
        let by_hand = LoadedGraph {
            graph: graph::load(common::root().join(by_hand)).unwrap(),
            path: project.root.join("graphs/flat.ron"),
        };
        let flat = graph::flatten(&grouped.graph, &project.groups).unwrap();
        let mut expected = cleared_positions(&by_hand.graph);
        expected.name = flat.graph.name.clone();
        expected.scene = flat.graph.scene.clone();
        assert_eq!(without_prefix(&flat.graph, "stroke_flow/"), expected);
        // The same pixels, exactly: flattening changes names, never the work.
        let a = render(&project, &grouped, None);
        let b = render(&project, &by_hand, None);
        assert!(
            a == b,
            "{} differs from its hand-flattened graph",
            grouped.path.display()
        );
    }
}

const NESTED: &str = r#"Graph(
    format: 1,
    name: "nested",
    scene: "../assets/scenes/still_life.gltf",
    nodes: {
        "scene": (kind: "scene"),
        "double": (kind: "group:double", params: {"sigma": 1.5}),
        "out": (kind: "output"),
    },
    links: [("scene.color", "double.color"), ("double.color", "out.color")],
    groups: {
        "double": (
            inputs: {"color": ["first.color"]},
            outputs: {"color": "second.color"},
            params: {"sigma": (node: "first", param: "sigma", also: ["second.sigma"])},
            nodes: {"first": (kind: "group:soft"), "second": (kind: "group:soft")},
            links: [("first.color", "second.color")],
        ),
        "soft": (
            inputs: {"color": ["blur.color"]},
            outputs: {"color": "blur.color"},
            params: {"sigma": (node: "blur", param: "sigma")},
            nodes: {"blur": (kind: "gaussian_blur", params: {"sigma": 4.0})},
        ),
    },
)"#;

const NESTED_BY_HAND: &str = r#"Graph(
    format: 1,
    name: "nested",
    scene: "../assets/scenes/still_life.gltf",
    nodes: {
        "scene": (kind: "scene"),
        "double/first/blur": (kind: "gaussian_blur", params: {"sigma": 1.5}),
        "double/second/blur": (kind: "gaussian_blur", params: {"sigma": 1.5}),
        "out": (kind: "output"),
    },
    links: [
        ("scene.color", "double/first/blur.color"),
        ("double/first/blur.color", "double/second/blur.color"),
        ("double/second/blur.color", "out.color"),
    ],
)"#;

fn in_graphs(project: &Project, text: &str) -> LoadedGraph {
    LoadedGraph {
        graph: common::graph(text),
        path: project.root.join("graphs/test.ron"),
    }
}

#[test]
fn nested_groups_flatten_to_paths_with_values_passed_down() {
    let project = common::project();
    let nested = in_graphs(&project, NESTED);
    let flat = graph::flatten(&nested.graph, &project.groups).unwrap();
    assert_eq!(
        flat.graph.nodes.keys().collect::<Vec<_>>(),
        ["double/first/blur", "double/second/blur", "out", "scene"]
    );
    assert_eq!(
        flat.graph.nodes["double/second/blur"].params["sigma"],
        graph::ParamValue::Number(1.5)
    );
    let plan = compile::compile_with(
        &nested.graph,
        &project.registry,
        &project.groups,
        &Request::default(),
    )
    .unwrap();
    let passes: Vec<String> = plan
        .passes
        .iter()
        .map(|p| format!("{}/{}", p.node, p.pass))
        .collect();
    assert!(
        passes.contains(&"double/second/blur/vertical".to_string()),
        "{passes:?}"
    );
    // Flattened by hand, the same pixels.
    let by_hand = in_graphs(&project, NESTED_BY_HAND);
    let mut renderer = Renderer::new_headless().unwrap();
    let a = render_with(&mut renderer, &project, &nested, None);
    let b = render_with(&mut renderer, &project, &by_hand, None);
    assert!(a == b, "the nested groups differ from their flat graph");
    // A target inside a group, by the path of its node or by a group node's output.
    let inner = render_with(
        &mut renderer,
        &project,
        &nested,
        Some("double/first/blur.color"),
    );
    let by_group = render_with(&mut renderer, &project, &nested, Some("double/first.color"));
    let first_by_hand = render_with(
        &mut renderer,
        &project,
        &by_hand,
        Some("double/first/blur.color"),
    );
    assert!(inner == first_by_hand && by_group == first_by_hand);
    assert!(inner != a, "the first blur alone is not the double blur");
}

#[test]
fn an_inline_group_round_trips_byte_identical() {
    let g = common::graph(NESTED);
    let text = graph::to_ron_string(&g).unwrap();
    let again = graph::from_ron_str(&text, "nested.ron").unwrap();
    assert_eq!(again, g);
    assert_eq!(graph::to_ron_string(&again).unwrap(), text);
    // Each group is laid out one node and one link per line, as a group file is.
    assert!(
        text.contains("    groups: {\n        \"double\": (\n"),
        "{text}"
    );
    assert!(
        text.contains("\n                \"first\": (kind: \"group:soft\", pos: (0.0, 0.0)),\n"),
        "{text}"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nested.ron");
    graph::save(&g, &path).unwrap();
    let first = std::fs::read(&path).unwrap();
    graph::save(&graph::load(&path).unwrap(), &path).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), first);
}

#[test]
fn shipped_group_files_are_in_canonical_form() {
    let mut files = Vec::new();
    atelier::files::collect_files(&common::root().join("groups"), "ron", &mut files);
    assert!(!files.is_empty());
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let group = graph::group::load_group(&path).unwrap();
        assert_eq!(
            graph::group::group_to_ron_string(&group).unwrap(),
            text,
            "{} is not in canonical form",
            path.display()
        );
    }
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn recursion_through_library_files_is_refused_with_the_chain() {
    let dir = common::temp_project();
    write(
        &dir.path().join("groups/a.ron"),
        r#"Group(format: 1, name: "a", outputs: {"color": "b.color"}, nodes: {"b": (kind: "group:b")})"#,
    );
    write(
        &dir.path().join("groups/b.ron"),
        r#"Group(format: 1, name: "b", outputs: {"color": "a.color"}, nodes: {"a": (kind: "group:a")})"#,
    );
    let project = Project::open(dir.path()).unwrap();
    let g = common::graph(
        r#"Graph(format: 1, nodes: {"g": (kind: "group:a"), "out": (kind: "output")}, links: [("g.color", "out.color")])"#,
    );
    let e = compile::compile_with(&g, &project.registry, &project.groups, &Request::default())
        .unwrap_err()
        .to_string();
    assert_eq!(e, "node `g/b/a`: group `a` uses itself: a → b → a");
    // Self-use, inline.
    let g = common::graph(
        r#"Graph(format: 1, nodes: {"g": (kind: "group:me")}, links: [], groups: {"me": (nodes: {"again": (kind: "group:me")})})"#,
    );
    let e = compile::compile(&g, &project.registry, &Request::default())
        .unwrap_err()
        .to_string();
    assert_eq!(e, "node `g/again`: group `me` uses itself: me → me");
}

#[test]
fn an_error_inside_a_library_group_names_the_group_node_and_file() {
    let dir = common::temp_project();
    write(
        &dir.path().join("groups/util/soft.ron"),
        r#"Group(format: 1, name: "soft", inputs: {"color": ["blur.color"]}, outputs: {"color": "blur.color"}, nodes: {"blur": (kind: "gaussian_blur", params: {"sigma": -1.0})})"#,
    );
    let project = Project::open(dir.path()).unwrap();
    let g = common::graph(
        r#"Graph(format: 1, nodes: {"scene": (kind: "scene"), "g": (kind: "group:soft"), "out": (kind: "output")}, links: [("scene.color", "g.color"), ("g.color", "out.color")])"#,
    );
    let errors = compile::compile_with(&g, &project.registry, &project.groups, &Request::default())
        .unwrap_err();
    let text = errors.to_string();
    assert!(
        text.starts_with("node `g/blur`: parameter `sigma`"),
        "{text}"
    );
    assert!(
        text.ends_with("(inside group node `g`: group `soft`, groups/util/soft.ron)"),
        "{text}"
    );
    assert_eq!(errors.0[0].node(), Some("g/blur"));
}

fn changed_render(
    session: &mut LiveSession,
    renderer: &mut Renderer,
    file: &Path,
) -> (atelier::reload::ReloadReport, Vec<f32>) {
    let file = std::fs::canonicalize(file).unwrap();
    let report = session.apply(&[file], renderer);
    let after = render_with(renderer, &session.project, &session.graph, None);
    (report, after)
}

#[test]
fn a_library_group_reload_updates_every_graph_that_uses_it() {
    let dir = common::temp_project();
    let file = dir.path().join("groups/oil/stroke_flow.ron");
    let mut renderer = Renderer::new_headless().unwrap();
    let mut sessions: Vec<LiveSession> = ["graphs/oil.ron", "graphs/oil_kuwahara.ron"]
        .iter()
        .map(|g| LiveSession::open(dir.path(), &dir.path().join(g), None).unwrap())
        .collect();
    let before: Vec<Vec<f32>> = sessions
        .iter()
        .map(|s| render_with(&mut renderer, &s.project, &s.graph, None))
        .collect();
    let text = std::fs::read_to_string(&file).unwrap();
    // Straighter strokes: the relaxed tensor blurred less.
    let edited = text.replace(r#"params: {"sigma": 12.0}"#, r#"params: {"sigma": 2.0}"#);
    assert_ne!(edited, text);
    std::fs::write(&file, &edited).unwrap();
    for (s, before) in sessions.iter_mut().zip(&before) {
        let (report, after) = changed_render(s, &mut renderer, &file);
        assert_eq!(report.groups, ["stroke_flow"], "{:?}", report.errors);
        assert!(report.errors.is_empty(), "{:?}", report.errors);
        assert!(report.needs_render());
        assert!(
            &after != before,
            "{} did not change",
            s.graph.path.display()
        );
    }
    // A broken version is reported; the last good one keeps rendering.
    let good: Vec<Vec<f32>> = sessions
        .iter()
        .map(|s| render_with(&mut renderer, &s.project, &s.graph, None))
        .collect();
    std::fs::write(&file, "Group(format: 1, nodes: {").unwrap();
    for (s, good) in sessions.iter_mut().zip(&good) {
        let (report, after) = changed_render(s, &mut renderer, &file);
        let errors: Vec<String> = report.errors.iter().map(|e| e.to_string()).collect();
        assert!(
            errors.iter().any(|e| e.contains("stroke_flow.ron")),
            "{errors:?}"
        );
        assert!(&after == good);
    }
}

#[test]
fn check_plan_names_passes_by_path_and_targets_reach_inside_groups() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
        .args(["check", "graphs/oil.ron", "--plan"])
        .current_dir(common::root())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("stroke_flow/tensor_relaxed/vertical [tensor_smoothing]"),
        "{text}"
    );
    let project = common::project();
    let oil = project.load_graph("graphs/oil.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let inside = render_with(&mut renderer, &project, &oil, Some("stroke_flow/flow.flow"));
    let by_group = render_with(&mut renderer, &project, &oil, Some("stroke_flow.flow"));
    assert!(inside == by_group);
    let r = renderer
        .render(
            &project,
            &oil,
            &RenderRequest {
                width: W,
                height: H,
                target: Some(SocketRef::parse("stroke_flow.flow").unwrap()),
                ..Default::default()
            },
        )
        .unwrap();
    assert_eq!(r.plan.outputs[0].socket, "stroke_flow.flow");
    assert_eq!(r.plan.outputs[0].source, "stroke_flow/flow.flow");
}

#[test]
fn a_group_node_presents_typed_sockets_and_parameters() {
    let project = common::project();
    let oil = project.load_graph("graphs/oil.ron").unwrap();
    let kinds = graph::group::Kinds::new(
        &project.registry,
        graph::GroupScope::new(&oil.graph, &project.groups),
    );
    let kind = kinds.get("group:stroke_flow").unwrap();
    let names = |s: &[atelier::registry::SocketDesc]| {
        s.iter()
            .map(|s| (s.name.clone(), s.ty))
            .collect::<BTreeMap<_, _>>()
    };
    use atelier::registry::SocketType::*;
    assert_eq!(
        names(&kind.desc.inputs),
        BTreeMap::from([
            ("abstraction_ctrl".to_string(), Control),
            ("color".to_string(), Color),
            ("edges".to_string(), Mask),
        ])
    );
    assert_eq!(
        names(&kind.desc.outputs),
        BTreeMap::from([
            ("edge_mask".to_string(), Mask),
            ("flow".to_string(), Vector)
        ])
    );
    let fidelity = kind.desc.param("stroke_fidelity").unwrap();
    assert_eq!(fidelity.default, graph::ParamValue::Number(1.2));
    // Edits check group sockets like any other.
    let mut g = oil.graph.clone();
    let e = graph::edit::connect(
        &mut g,
        kinds,
        SocketRef::new("stroke_flow", "flow"),
        SocketRef::new("out", "color"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("takes Color"), "{e}");
    // A new group node is named after its group.
    let id = graph::edit::add_node(&mut g, kinds, "group:stroke_flow", (0.0, 0.0)).unwrap();
    assert_eq!(id, "stroke_flow_2");
    let missing = graph::edit::add_node(&mut g, kinds, "group:nowhere", (0.0, 0.0));
    assert!(missing.is_err());
    let _ = GroupLibrary::default();
}

#[test]
fn make_group_then_ungroup_keeps_the_plan_and_the_graph() {
    let project = common::project();
    let loaded = project.load_graph("graphs/watercolor.ron").unwrap();
    let mut g = loaded.graph.clone();
    let mut groups = std::mem::take(&mut g.groups);
    let ids = vec!["darken".to_string(), "gaps".to_string()];
    let made =
        graph::regroup::make_group(&mut g, &mut groups, &project.groups, &ids, "edges").unwrap();
    // The group is named as asked; its node takes a free id (`edges` is a node already).
    assert_eq!(
        (made.group.as_str(), made.node.as_str()),
        ("edges", "edges_2")
    );
    g.groups = groups;
    let flat = graph::flatten(&g, &project.groups).unwrap();
    let mut expected = cleared_positions(&loaded.graph);
    expected.frames = flat.graph.frames.clone();
    assert_eq!(without_prefix(&flat.graph, "edges_2/"), expected);
    let grouped = LoadedGraph {
        graph: g.clone(),
        path: loaded.path.clone(),
    };
    let mut renderer = Renderer::new_headless().unwrap();
    let a = render_with(&mut renderer, &project, &loaded, None);
    let b = render_with(&mut renderer, &project, &grouped, None);
    assert!(a == b, "grouping changed the picture");
    let groups = std::mem::take(&mut g.groups);
    graph::regroup::ungroup(&mut g, &groups, &project.groups, &made.node).unwrap();
    assert_eq!(g, loaded.graph);
}

#[test]
fn copied_group_nodes_bring_their_groups_and_a_clash_is_renamed() {
    let source = common::graph(NESTED);
    let text = graph::edit::copy(&source, &["double".to_string()]);
    // Into a graph whose own `soft` is something else.
    let mut target = common::graph(
        r#"Graph(format: 1, nodes: {}, links: [], groups: {"soft": (nodes: {"c": (kind: "constant")})})"#,
    );
    let ids = graph::edit::paste(&mut target, &text, (0.0, 0.0)).unwrap();
    assert_eq!(ids, ["double"]);
    assert_eq!(
        target.groups.keys().collect::<Vec<_>>(),
        ["double", "soft", "soft_2"]
    );
    assert_eq!(
        target.groups["soft"].nodes.keys().collect::<Vec<_>>(),
        ["c"]
    );
    assert_eq!(target.groups["soft_2"], source.groups["soft"]);
    assert!(
        target.groups["double"]
            .nodes
            .values()
            .all(|n| n.kind == "group:soft_2")
    );
    // It flattens to what the source's node flattens to.
    let project = common::project();
    let mut both = source.clone();
    both.nodes.retain(|id, _| id == "double");
    both.links.clear();
    both.exposed.clear();
    let a = graph::flatten(&both, &project.groups).unwrap().graph.nodes;
    let b = graph::flatten(&target, &project.groups)
        .unwrap()
        .graph
        .nodes;
    assert_eq!(a, b);
    // Pasting again shares the groups already there.
    graph::edit::paste(&mut target, &text, (40.0, 40.0)).unwrap();
    assert_eq!(target.groups.len(), 3);
}
