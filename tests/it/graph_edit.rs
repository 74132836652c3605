//! The editor's edits and undo history, without a window: links are checked before they are
//! made, refused edits leave the graph as it was, undo and redo restore exact graphs.

use crate::common;
use atelier::editor::document::Document;
use atelier::graph::SocketRef;
use atelier::graph::edit::{self, EditError};
use atelier::project::Project;

fn project() -> Project {
    Project::open(env!("CARGO_MANIFEST_DIR")).expect("project opens")
}

#[test]
fn links_are_refused_with_the_reason() {
    let p = project();
    let g = p.load_graph("graphs/watercolor.ron").expect("loads").graph;
    let r = &p.registry;
    let err = edit::check_link(
        &g,
        r,
        &SocketRef::new("scene", "depth"),
        &SocketRef::new("darken", "color"),
    )
    .expect_err("depth into colour")
    .to_string();
    assert!(
        err.contains("Depth") && err.contains("Color") && err.contains("scene.depth"),
        "{err}"
    );
    let err = edit::check_link(
        &g,
        r,
        &SocketRef::new("aa", "color"),
        &SocketRef::new("prep", "color"),
    )
    .expect_err("a cycle")
    .to_string();
    assert!(err.contains("cycle"), "{err}");
    let err = edit::check_link(
        &g,
        r,
        &SocketRef::new("darken", "color"),
        &SocketRef::new("darken", "color"),
    )
    .expect_err("itself")
    .to_string();
    assert!(err.contains("itself"), "{err}");
    let err = edit::check_link(
        &g,
        r,
        &SocketRef::new("scene", "colour"),
        &SocketRef::new("darken", "color"),
    )
    .expect_err("no such socket")
    .to_string();
    assert!(err.contains("no output socket `colour`"), "{err}");
}

#[test]
fn connect_replaces_the_link_into_an_input() {
    let p = project();
    let mut g = p.load_graph("graphs/watercolor.ron").expect("loads").graph;
    let to = SocketRef::new("aa", "color");
    edit::connect(
        &mut g,
        &p.registry,
        SocketRef::new("scene", "color"),
        to.clone(),
    )
    .expect("linked");
    let into: Vec<_> = g.link_into(&to).collect();
    assert_eq!(into.len(), 1);
    assert_eq!(into[0].from(), &SocketRef::new("scene", "color"));
}

#[test]
fn undo_redo_and_gestures() {
    let p = project();
    let loaded = p.load_graph("graphs/watercolor.ron").expect("loads");
    let original = loaded.graph.clone();
    let mut doc = Document::new(loaded);
    // A drag: many edits, one step.
    for v in [0.1, 0.2, 0.3] {
        doc.try_edit(Some("param:darken.intensity"), |g| {
            edit::set_param(
                g,
                &p.registry,
                "darken",
                "intensity",
                atelier::graph::ParamValue::Number(v),
            )
        })
        .expect("set");
    }
    doc.end_gesture();
    let dragged = doc.graph().clone();
    // A refused edit changes nothing and leaves no step.
    let refused = doc.try_edit(None, |g| {
        edit::connect(
            g,
            &p.registry,
            SocketRef::new("scene", "depth"),
            SocketRef::new("darken", "color"),
        )
    });
    assert!(refused.is_err());
    assert_eq!(doc.graph(), &dragged);
    assert!(doc.is_dirty());
    assert!(doc.undo());
    assert_eq!(doc.graph(), &original, "one undo undoes the whole drag");
    assert!(!doc.undo(), "nothing else to undo");
    assert!(doc.redo());
    assert_eq!(doc.graph(), &dragged);
    // Setting the default again removes the value from the file.
    doc.try_edit(None, |g| {
        edit::set_param(
            g,
            &p.registry,
            "darken",
            "intensity",
            atelier::graph::ParamValue::Number(1.0),
        )
    })
    .expect("set");
    assert!(!doc.graph().nodes["darken"].params.contains_key("intensity"));
}

#[test]
fn paste_renames_and_arrange_puts_sources_left() {
    let p = project();
    let mut g = p.load_graph("graphs/watercolor.ron").expect("loads").graph;
    let text = edit::copy(&g, &["scene".to_string(), "prep".to_string()]);
    let new = edit::paste(&mut g, &text, (40.0, 40.0)).expect("pasted");
    assert_eq!(new.len(), 2);
    assert!(
        new.iter().all(|id| id == "scene_2" || id == "prep_2"),
        "{new:?}"
    );
    assert!(edit::paste(&mut g, "not nodes", (0.0, 0.0)).is_err());
    edit::arrange(&mut g);
    let x = |id: &str| g.nodes[id].pos.0;
    assert!(x("scene") < x("prep") && x("prep") < x("aa") && x("aa") < x("out"));
    edit::remove_nodes(&mut g, &["darken".to_string()]);
    assert!(
        !g.links
            .iter()
            .any(|l| l.from().node == "darken" || l.to().node == "darken")
    );
    assert!(!g.exposed.values().any(|e| e.node == "darken"));
}

#[test]
fn refused_edits_say_what_and_where_as_values() {
    use atelier::registry::{ParamError, SocketType};
    let p = project();
    let mut g = p.load_graph("graphs/watercolor.ron").expect("loads").graph;
    let r = &p.registry;
    let (from, to) = (
        SocketRef::new("scene", "depth"),
        SocketRef::new("darken", "color"),
    );
    assert_eq!(
        edit::check_link(&g, r, &from, &to),
        Err(EditError::TypeMismatch {
            from: from.clone(),
            to: to.clone(),
            from_type: SocketType::Depth,
            to_type: SocketType::Color,
        })
    );
    let missing = SocketRef::new("nowhere", "color");
    assert_eq!(
        edit::check_link(&g, r, &missing, &to),
        Err(EditError::UnknownNode {
            node: "nowhere".to_string()
        })
    );
    let e = edit::add_node(&mut g, r, "no_such_kind", (0.0, 0.0)).expect_err("unknown kind");
    assert_eq!(e.to_string(), "unknown node kind `no_such_kind`");
    // `darken.intensity` is a Float: a bool does not fit it.
    let e = edit::set_param(
        &mut g,
        r,
        "darken",
        "intensity",
        atelier::graph::ParamValue::Bool(true),
    )
    .expect_err("a bool for a float");
    match &e {
        EditError::BadParam {
            node,
            param,
            source: ParamError::WrongType { .. },
        } => assert_eq!((node.as_str(), param.as_str()), ("darken", "intensity")),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        e.to_string(),
        "node `darken`: parameter `intensity`: value true does not fit a Float parameter"
    );
    let e = edit::paste(&mut g, "AtelierNodes(nodes: {}, links: [])", (0.0, 0.0))
        .expect_err("nothing to paste");
    assert_eq!(e, EditError::EmptyClipboard);
}

/// The zoom at which a laid-out graph fits a canvas of `w` x `h` points (nodes about
/// 260 x 290 graph units), as the editor's Fit computes it.
fn fitted_zoom(g: &atelier::graph::Graph, w: f32, h: f32) -> f32 {
    let xs: Vec<f32> = g.nodes.values().map(|n| n.pos.0).collect();
    let ys: Vec<f32> = g.nodes.values().map(|n| n.pos.1).collect();
    let span = |v: &[f32], extent: f32| {
        v.iter().copied().fold(f32::NEG_INFINITY, f32::max)
            - v.iter().copied().fold(f32::INFINITY, f32::min)
            + extent
    };
    (w / span(&xs, 260.0)).min(h / span(&ys, 290.0)) * 0.95
}

#[test]
fn arranging_for_the_canvas_wraps_a_style_into_a_readable_block() {
    let p = project();
    for file in [
        "graphs/watercolor.ron",
        "graphs/oil.ron",
        "graphs/charcoal.ron",
    ] {
        let mut g = p.load_graph(file).expect("loads").graph;
        let original = g.clone();
        // The editor's canvas in a 1400 x 860 window is about 540 x 780 points.
        atelier::graph::layout::arrange_in(&mut g, 540.0 / 780.0);
        let wrapped = fitted_zoom(&g, 540.0, 780.0);
        let mut row = g.clone();
        edit::arrange(&mut row);
        let one_row = fitted_zoom(&row, 540.0, 780.0);
        assert!(
            wrapped > 2.0 * one_row && wrapped > 0.2,
            "{file}: fitted zoom {wrapped} wrapped, {one_row} in one row"
        );
        // Only positions move.
        for (id, n) in &g.nodes {
            let mut moved = original.nodes[id].clone();
            moved.pos = n.pos;
            assert_eq!(&moved, n, "{file}: {id}");
        }
        assert_eq!(g.links, original.links);
        // Every link runs forward: within a band to the right, or to a later band.
        for l in &g.links {
            let (a, b) = (&g.nodes[&l.from().node].pos, &g.nodes[&l.to().node].pos);
            assert!(b.0 > a.0 || b.1 > a.1, "{file}: {l:?} runs backwards");
        }
    }
}

#[test]
fn atelier_arrange_rewrites_positions_only_and_refuses_a_bad_aspect() {
    let dir = tempfile::tempdir().expect("temp dir");
    let copy = dir.path().join("watercolor.ron");
    std::fs::copy(common::root().join("graphs/watercolor.ron"), &copy).expect("copied");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_atelier"))
            .args(args)
            .output()
            .expect("runs")
    };
    let out = run(&["arrange", copy.to_str().unwrap(), "--aspect", "0.5"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let before = atelier::graph::load(common::root().join("graphs/watercolor.ron")).unwrap();
    let after = atelier::graph::load(&copy).unwrap();
    assert_eq!(before.links, after.links);
    assert_eq!(before.exposed, after.exposed);
    assert!(
        before
            .nodes
            .iter()
            .any(|(id, n)| after.nodes[id].pos != n.pos)
    );
    let bad = run(&["arrange", copy.to_str().unwrap(), "--aspect", "0"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("`0`: give the view's width / height"));
    let missing = run(&["arrange", "/nonexistent/graph.ron"]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/graph.ron"));
}
