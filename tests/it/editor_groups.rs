//! Node groups in the editor (egui_kittest): Ctrl+G groups the selected nodes, Tab enters
//! and leaves the group (with a breadcrumb), Ctrl+Alt+G ungroups, undo covers each step,
//! group nodes show thumbnails, library groups are in the add-node search and a change of
//! their file updates the picture.

use crate::editor::{open, open_copy};
use atelier::editor::EditorApp;
use atelier::editor::inspector::Change;
use atelier::graph::ParamValue;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

/// Shift-click on a node's frame (its top-left margin: the title takes clicks to show the
/// node in the inspector): adds it to the canvas selection.
fn shift_click_node(h: &mut Harness<'static, EditorApp>, id: &str) {
    let pos = h.state().doc().graph().nodes[id].pos;
    let canvas = h.state().canvas();
    let at = canvas.to_screen(egui::pos2(pos.0 + 3.0, pos.1 + 3.0));
    h.hover_at(at);
    h.run();
    // The canvas reads the modifiers held, not those of the click event.
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::SHIFT));
    h.run();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::SHIFT,
        });
        h.run_steps(2);
    }
    h.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    h.run();
}

/// The viewport's picture once it renders with the orbit camera (the first render uses the
/// scene file's camera, which the orbit reproduces only to rounding).
fn settled_picture(h: &mut Harness<'static, EditorApp>) -> image::RgbaImage {
    h.state_mut().render();
    h.run_steps(2);
    let first = h.state().viewport_image().expect("picture");
    h.state_mut().render();
    h.run_steps(2);
    let again = h.state().viewport_image().expect("picture");
    assert!(
        first == again,
        "the viewport renders the same picture twice"
    );
    again
}

fn select(h: &mut Harness<'static, EditorApp>, ids: &[&str]) {
    let graph = h.state().doc().graph().clone();
    let ids: Vec<String> = ids.iter().map(|s| s.to_string()).collect();
    h.state_mut().canvas_mut().frame_nodes(&graph, &ids);
    h.run_steps(4);
    for id in &ids {
        shift_click_node(h, id);
    }
    let ctx = h.ctx.clone();
    let mut selected = h.state().canvas().selected(&ctx);
    selected.sort();
    assert_eq!(selected, ids, "the shift-clicks select the nodes");
}

#[test]
fn group_enter_leave_and_ungroup_from_the_keyboard_with_undo() {
    let (mut h, _project, _recovery) = open_copy("graphs/watercolor.ron");
    h.run_steps(4);
    let original = h.state().doc().root().clone();
    let before = settled_picture(&mut h);
    select(&mut h, &["darken", "gaps"]);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::G);
    h.run_steps(6);
    let root = h.state().doc().root().clone();
    assert_eq!(root.nodes["group"].kind, "group:group");
    assert!(!root.nodes.contains_key("darken") && !root.nodes.contains_key("gaps"));
    let group = &root.groups["group"];
    assert_eq!(group.nodes.keys().collect::<Vec<_>>(), ["darken", "gaps"]);
    // The crossing links became its sockets: color in and out, edges, edge_ctrl.
    assert_eq!(
        group.inputs.keys().collect::<Vec<_>>(),
        ["color", "edge_ctrl", "edges"]
    );
    assert_eq!(group.outputs.keys().collect::<Vec<_>>(), ["color"]);
    assert_eq!(root.exposed["edge_darkening"].node, "group");
    // What renders is exactly what rendered.
    let grouped = h.state().viewport_image().expect("picture");
    assert!(before == grouped, "grouping changed the picture");
    assert!(
        h.state().thumbnail_image("group").is_some(),
        "the group node has a thumbnail"
    );
    // Saved, the group is in the file and loads as it was.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.run_steps(3);
    let saved = atelier::graph::load(h.state().doc().path()).expect("saved graph loads");
    assert_eq!(&saved, h.state().doc().root());
    // Tab on the selected group node enters it; the breadcrumb says where the canvas is.
    select(&mut h, &["group"]);
    h.key_press(egui::Key::Tab);
    h.run_steps(6);
    assert_eq!(h.state().doc().view(), ["group"]);
    assert_eq!(
        h.state().doc().graph().nodes.keys().collect::<Vec<_>>(),
        ["darken", "gaps"]
    );
    h.get_by_label("group group");
    h.get_by_label("watercolor");
    // One more render with nothing changed: every pass shows as kept by the pass cache, as it
    // would after any further frame (whether one came before depends on timing).
    h.state_mut().render();
    h.run_steps(2);
    crate::editor::snapshot(&mut h, "editor_inside_a_group");
    assert!(
        h.state().thumbnail_image("darken").is_some(),
        "nodes inside the group have thumbnails"
    );
    // An edit inside is an edit of the group, undoable like any.
    h.state_mut().apply_change(Change::Param {
        node: "gaps".into(),
        param: "width".into(),
        value: ParamValue::Number(5.0),
    });
    h.run_steps(2);
    assert_eq!(
        h.state().doc().root().groups["group"].nodes["gaps"].params["width"],
        ParamValue::Number(5.0)
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert!(
        !h.state().doc().root().groups["group"].nodes["gaps"]
            .params
            .contains_key("width")
    );
    assert_eq!(h.state().doc().view(), ["group"], "undo stays inside");
    // Tab with no group node selected leaves.
    h.key_press(egui::Key::Tab);
    h.run_steps(4);
    assert!(h.state().doc().view().is_empty());
    assert!(h.query_by_label("(Tab leaves)").is_none());
    // Ctrl+Alt+G takes it apart: the graph is the original again, group definition and all.
    select(&mut h, &["group"]);
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::ALT,
        egui::Key::G,
    );
    h.run_steps(6);
    assert_eq!(h.state().doc().root(), &original);
    let ungrouped = h.state().viewport_image().expect("picture");
    assert!(before == ungrouped);
    // Undo: grouped again; undo: the original; redo: grouped.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().root(), &root);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(h.state().doc().root(), &original);
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run_steps(2);
    assert_eq!(h.state().doc().root(), &root);
}

#[test]
fn library_groups_are_in_the_add_node_search_and_entered_read_only() {
    let (mut h, _d) = open("graphs/oil.ron");
    h.run_steps(4);
    let found = atelier::editor::palette::matches(h.state().kinds(), "stroke flow", None);
    assert_eq!(
        found.first().map(|k| k.desc.name.as_str()),
        Some("group:stroke_flow")
    );
    assert!(h.state().thumbnail_image("stroke_flow").is_some());
    // Tab shows a library group's nodes and targets, read-only: its file is shared by every
    // graph that uses it.
    select(&mut h, &["stroke_flow"]);
    h.key_press(egui::Key::Tab);
    h.run_steps(4);
    assert_eq!(h.state().doc().view(), ["stroke_flow"]);
    assert!(h.state().doc().graph().nodes.contains_key("tensor_relaxed"));
    h.get_by_label("(library group, read-only: groups/oil/stroke_flow.ron)");
    assert!(h.state().thumbnail_image("tensor_relaxed").is_some());
    let root = h.state().doc().root().clone();
    h.state_mut().apply_change(Change::Param {
        node: "tensor_relaxed".into(),
        param: "sigma".into(),
        value: ParamValue::Number(3.0),
    });
    let why = h.state().refusal().unwrap_or_default().to_string();
    assert!(why.contains("is a library group, shown read-only"), "{why}");
    assert_eq!(h.state().doc().root(), &root);
    assert!(!h.state().doc().can_undo());
    h.key_press(egui::Key::Tab);
    h.run_steps(3);
    assert!(h.state().doc().view().is_empty());
}

#[test]
fn a_library_group_changed_on_disk_updates_the_open_graph() {
    let (mut h, project, _recovery) = open_copy("graphs/oil.ron");
    h.run_steps(4);
    let before = settled_picture(&mut h);
    let file = project.path().join("groups/oil/stroke_flow.ron");
    let text = std::fs::read_to_string(&file).unwrap();
    let wait_for = |h: &mut Harness<'static, EditorApp>, done: &dyn Fn(&EditorApp) -> bool| {
        let start = std::time::Instant::now();
        while !done(h.state()) && start.elapsed() < std::time::Duration::from_secs(10) {
            std::thread::sleep(std::time::Duration::from_millis(50));
            h.run_steps(2);
        }
    };
    // A broken version badges the group node; the picture stays.
    std::fs::write(&file, "Group(format: 1, nodes: {").unwrap();
    wait_for(&mut h, &|a| a.node_errors().contains_key("stroke_flow"));
    let badge = h.state().node_errors().get("stroke_flow").cloned();
    assert!(
        badge
            .as_deref()
            .unwrap_or_default()
            .contains("stroke_flow.ron"),
        "{badge:?}\n{:?}",
        h.state().messages()
    );
    assert!(h.state().viewport_image().expect("picture") == before);
    // A good one replaces it, and the picture follows.
    std::fs::write(
        &file,
        text.replace(r#"params: {"sigma": 12.0}"#, r#"params: {"sigma": 2.0}"#),
    )
    .unwrap();
    wait_for(&mut h, &|a| {
        a.node_errors().is_empty() && a.viewport_image().is_some_and(|i| i != before)
    });
    assert!(
        h.state().node_errors().is_empty(),
        "{:?}",
        h.state().node_errors()
    );
    assert!(h.state().viewport_image().expect("picture") != before);
}
