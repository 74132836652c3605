//! The editor as a look-dev artist meets it (issue 21): search that finds what is typed, find
//! node, errors you cannot miss and a quiet state for what is merely incomplete, the inspector's
//! filter, and a breakdown whose rows stay put.

use crate::common;
use crate::editor::{focused_text_input, open};
use atelier::editor::EditorApp;
use atelier::editor::canvas::CanvasAction;
use atelier::editor::palette;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

fn names(search: &str) -> Vec<String> {
    let project = common::project();
    palette::matches(&project.registry, search, None)
        .iter()
        .map(|k| k.desc.name.clone())
        .collect()
}

#[test]
fn the_add_node_search_ranks_names_before_descriptions() {
    let gauss = names("gauss");
    assert_eq!(
        gauss.first().map(String::as_str),
        Some("gaussian_blur"),
        "{gauss:?}"
    );
    // "blur" is in several names and in more descriptions: the names come first.
    let blur = names("blur");
    let first_doc_only = blur
        .iter()
        .position(|n| !n.contains("blur"))
        .unwrap_or(blur.len());
    assert!(
        blur[..first_doc_only].len() >= 2
            && blur[first_doc_only..].iter().all(|n| !n.contains("blur")),
        "{blur:?}"
    );
    // Letters in order, not a substring: "edark" finds edge darkening.
    assert_eq!(
        names("edark").first().map(String::as_str),
        Some("edge_darkening")
    );
}

#[test]
fn escape_closes_the_palette_and_a_picked_kind_lands_in_view() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let before = h.state().doc().graph().nodes.len();
    h.get_by_label("Add node…").click();
    h.run();
    assert!(
        h.query_by_label("Add node").is_some(),
        "the palette is open"
    );
    h.key_press(egui::Key::Escape);
    h.run();
    assert!(h.query_by_label("Add node").is_none(), "Escape closed it");
    h.get_by_label("Add node…").click();
    h.run();
    focused_text_input(&h).type_text("gauss");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run();
    let app = h.state();
    assert_eq!(
        app.doc().graph().nodes.len(),
        before + 1,
        "Enter added the first match"
    );
    let (id, node) = app
        .doc()
        .graph()
        .nodes
        .iter()
        .find(|(_, n)| n.kind == "gaussian_blur")
        .expect("a gaussian blur");
    let on_screen = app
        .canvas()
        .to_screen(egui::pos2(node.pos.0 + 100.0, node.pos.1 + 60.0));
    // The central panel, between the left and right panels of the 1400x860 window.
    let canvas = egui::Rect::from_min_max(egui::pos2(300.0, 30.0), egui::pos2(840.0, 810.0));
    assert!(
        canvas.contains(on_screen),
        "`{id}` at {on_screen:?}, off the canvas"
    );
}

#[test]
fn ctrl_f_finds_a_node_and_brings_it_into_view_and_the_inspector() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::F);
    h.run();
    assert!(h.query_by_label("Find node").is_some());
    focused_text_input(&h).type_text("distort");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run_steps(4);
    let app = h.state();
    assert_eq!(app.focus(), Some("distortion"));
    let node = &app.doc().graph().nodes["distortion"];
    let middle = app
        .canvas()
        .to_screen(egui::pos2(node.pos.0 + 130.0, node.pos.1 + 145.0));
    // The canvas is the central panel, between the left and right panels.
    assert!(
        (middle.x - 570.0).abs() < 120.0 && (middle.y - 420.0).abs() < 120.0,
        "the node's middle is at {middle:?}"
    );
    assert!(
        h.get_all_by_label("distortion")
            .any(|n| n.rect().left() < 300.0),
        "the inspector (left panel) shows the node"
    );
    assert!(h.query_by_label("Find node").is_none(), "the window closed");
}

#[test]
fn an_unconnected_node_is_incomplete_not_an_error_and_the_count_jumps_to_it() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let id = h
        .state_mut()
        .add_node("gaussian_blur", (-3000.0, 2000.0))
        .expect("added");
    h.state_mut()
        .canvas_action(CanvasAction::Focus("prep".to_string()));
    h.state_mut().render();
    h.run();
    let app = h.state();
    assert!(app.node_errors().is_empty(), "{:?}", app.node_errors());
    assert!(
        app.node_incomplete()
            .get(&id)
            .is_some_and(|m| m.contains("required input `color`")),
        "{:?}",
        app.node_incomplete()
    );
    h.get_by_label("◌ 1 incomplete").click();
    h.run_steps(4);
    assert_eq!(
        h.state().focus(),
        Some(id.as_str()),
        "the count jumped to the node"
    );
}

#[test]
fn an_error_is_counted_in_the_toolbar_and_shown_in_the_inspector() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.state_mut().doc_mut().edit(None, |g| {
        let mut broken = atelier::graph::Node::new("no_such_kind");
        broken.pos = (2400.0, 600.0);
        g.nodes.insert("broken".to_string(), broken);
    });
    h.state_mut().render();
    h.run();
    assert!(h.state().node_errors().contains_key("broken"));
    h.get_by_label("⚠ 1 error").click();
    h.run_steps(4);
    assert_eq!(h.state().focus(), Some("broken"));
    h.get_by_label_contains("⚠ node `broken`");
}

#[test]
fn the_inspector_filter_narrows_the_style_parameters() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    assert!(h.query_by_label("bleeding radius").is_some());
    h.get_by_label("filter").click();
    h.run();
    focused_text_input(&h).type_text("edge dark");
    h.run_steps(3);
    assert!(
        h.query_by_label("bleeding radius").is_none(),
        "filtered out"
    );
    assert!(h.query_by_label("edge darkening").is_some(), "kept");
}

#[test]
fn a_muted_pass_keeps_its_row_and_a_click_on_a_pass_selects_its_node() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let rows = |h: &Harness<'static, EditorApp>| -> Vec<String> {
        let mut found: Vec<(f32, String)> = ["bleed", "darken", "gaps", "darken (muted)"]
            .iter()
            .filter_map(|l| {
                // The breakdown is in the right panel.
                h.query_all_by_label(l)
                    .find(|n| n.rect().left() > 840.0)
                    .map(|n| (n.rect().top(), l.to_string()))
            })
            .collect();
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        found.into_iter().map(|(_, l)| l).collect()
    };
    h.run_steps(3);
    assert_eq!(rows(&h), ["bleed", "darken", "gaps"]);
    h.state_mut()
        .canvas_action(CanvasAction::Mute("darken".to_string(), true));
    h.state_mut().render();
    h.run_steps(3);
    assert_eq!(rows(&h), ["bleed", "darken (muted)", "gaps"]);
    h.get_all_by_label("gaps")
        .find(|n| n.rect().left() > 840.0)
        .expect("the gaps row")
        .click();
    h.run_steps(3);
    assert_eq!(h.state().focus(), Some("gaps"));
}

/// Clicks the name of output `socket` of the node find brought into view (accesskit gives the
/// canvas's widgets in graph space; the canvas maps them to the screen).
fn click_output_name(h: &mut Harness<'static, EditorApp>, node: &str, socket: &str) {
    let pos = h.state().doc().graph().nodes[node].pos;
    // The node's own rows: right of its left edge, within its box (outputs are right-aligned).
    let body = egui::Rect::from_min_size(egui::pos2(pos.0, pos.1), egui::vec2(360.0, 290.0));
    let r = h
        .get_all_by_label(socket)
        .map(|n| n.rect())
        .filter(|r| body.contains(r.center()))
        .max_by(|a, b| a.right().total_cmp(&b.right()))
        .unwrap_or_else(|| panic!("the output name `{socket}` of `{node}`"));
    let at = h.state().canvas().to_screen(r.center());
    h.hover_at(at);
    h.run();
    h.drag_at(at);
    h.run();
    h.drop_at(at);
    h.run_steps(3);
}

#[test]
fn the_second_output_of_a_node_can_be_clicked_to_view_it() {
    for (node, first, second) in [
        ("edges", "edges", "edge_data"),
        ("filters", "bleeding", "edges"),
    ] {
        let (mut h, _d) = open("graphs/watercolor.ron");
        h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::F);
        h.run();
        focused_text_input(&h).type_text(node);
        h.run();
        h.key_press(egui::Key::Enter);
        h.run_steps(6);
        assert_eq!(h.state().focus(), Some(node));
        for socket in [second, first] {
            click_output_name(&mut h, node, socket);
            assert_eq!(
                h.state().shown().map(|r| r.to_string()),
                Some(format!("{node}.{socket}")),
                "clicking the name of output `{socket}` of `{node}` views it"
            );
        }
    }
}

#[test]
fn a_data_target_is_ranged_into_the_picture_and_each_target_keeps_its_view() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    assert_eq!(h.state().view().exposure, 0.0);
    h.state_mut()
        .canvas_action(CanvasAction::View(atelier::graph::SocketRef::new(
            "scene", "depth",
        )));
    h.run_steps(3);
    // Eye depths of the still life are about 8 to 15 scene units: white without a range.
    let depth = *h.state().view();
    assert!(
        depth.exposure < -2.5 && depth.exposure > -5.0 && !depth.srgb,
        "{depth:?}"
    );
    let picture = h.state().viewport_image().expect("picture");
    let mean = picture.pixels().map(|p| f64::from(p.0[0])).sum::<f64>()
        / f64::from(picture.width() * picture.height());
    assert!(
        mean > 30.0 && mean < 240.0,
        "depth shows as a range of greys ({mean})"
    );
    h.state_mut()
        .canvas_action(CanvasAction::View(atelier::graph::SocketRef::new(
            "lighting", "color",
        )));
    h.run_steps(3);
    assert_eq!(
        h.state().view().exposure,
        0.0,
        "a colour target starts at 0 EV"
    );
    assert!(h.state().view().srgb);
    h.state_mut()
        .canvas_action(CanvasAction::View(atelier::graph::SocketRef::new(
            "scene", "depth",
        )));
    h.run_steps(3);
    assert_eq!(*h.state().view(), depth, "depth keeps the view it had");
}

/// An edit that makes the document unsaved.
fn edit(h: &mut Harness<'static, EditorApp>) {
    h.state_mut()
        .apply_change(atelier::editor::inspector::Change::Exposed {
            name: "edge_darkening".to_string(),
            value: atelier::graph::ParamValue::Number(2.0),
        });
    h.run();
    assert!(h.state().doc().is_dirty());
}

#[test]
fn opening_another_graph_over_unsaved_edits_asks_first() {
    use atelier::editor::prompt::{Answer, Replacing};
    let (mut h, project, recovery) = crate::editor::open_copy("graphs/watercolor.ron");
    let oil = project.path().join("graphs/oil.ron");
    edit(&mut h);
    h.state_mut().replace_asking(Replacing::Open(oil.clone()));
    h.run();
    h.get_by_label("Unsaved edits");
    // Cancel: nothing changes.
    h.get_by_label("Cancel").click();
    h.run();
    assert!(h.state().pending().is_none());
    assert!(h.state().doc().path().ends_with("watercolor.ron"));
    assert!(h.state().doc().is_dirty(), "the edits are still there");
    // Discard: the other graph opens and no recovery file is left for this one.
    h.state_mut().replace_asking(Replacing::Open(oil.clone()));
    h.run();
    h.get_by_label("Discard").click();
    h.run();
    assert!(h.state().doc().path().ends_with("oil.ron"));
    let left: Vec<_> = std::fs::read_dir(recovery.path())
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "recovery files after Discard: {left:?}");
    // Save: the edit reaches the file, then the other graph opens.
    let water = project.path().join("graphs/watercolor.ron");
    h.state_mut().replace_asking(Replacing::Open(water.clone()));
    h.run();
    edit(&mut h);
    h.state_mut().replace_asking(Replacing::Open(oil));
    h.run();
    h.state_mut().answer(Answer::Save);
    h.run();
    assert!(h.state().doc().path().ends_with("oil.ron"));
    let saved = atelier::graph::load(&water).expect("saved graph");
    assert_eq!(
        saved.exposed["edge_darkening"].default,
        atelier::graph::ParamValue::Number(2.0)
    );
}

#[test]
fn quit_closes_at_once_without_edits_and_asks_with_them() {
    let (mut clean, _c) = open("graphs/watercolor.ron");
    clean.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Q);
    clean.run();
    assert!(clean.state().pending().is_none() && clean.state().is_closing());
    let (mut h, _d) = open("graphs/watercolor.ron");
    edit(&mut h);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Q);
    h.run();
    h.get_by_label("Unsaved edits");
    assert!(!h.state().is_closing());
    h.key_press(egui::Key::Escape);
    h.run();
    assert!(h.state().pending().is_none(), "Escape is Cancel");
    assert!(!h.state().is_closing());
    h.get_by_label("Quit").click();
    h.run();
    h.get_by_label("Discard").click();
    h.run();
    assert!(h.state().is_closing(), "Discard quits");
}

#[test]
fn a_node_thumbnail_can_be_switched_off_alone() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    let has = |h: &Harness<'static, EditorApp>, socket: &str| {
        h.state()
            .plan()
            .is_some_and(|p| p.outputs.iter().any(|o| o.socket == socket))
    };
    assert!(has(&h, "darken.color") && has(&h, "gaps.color"));
    h.state_mut()
        .canvas_action(CanvasAction::Thumbnail("darken".to_string(), false));
    h.run_steps(3);
    assert!(
        !has(&h, "darken.color"),
        "its output is no longer rendered for a thumbnail"
    );
    assert!(has(&h, "gaps.color"), "the others stay");
    h.state_mut()
        .canvas_action(CanvasAction::Thumbnail("darken".to_string(), true));
    h.run_steps(3);
    assert!(has(&h, "darken.color"));
}

#[test]
fn a_click_on_the_minimap_moves_the_view_there() {
    let (mut h, _d) = open("graphs/oil.ron");
    h.run_steps(3);
    let map = h.get_by_label("minimap").rect();
    let before = h.state().canvas().view_center();
    // Near a corner of the map: far from the view's middle.
    let corner = map.right_bottom() - egui::vec2(3.0, 3.0);
    h.hover_at(corner);
    h.run();
    h.drag_at(corner);
    h.run();
    h.drop_at(corner);
    h.run_steps(3);
    let after = h.state().canvas().view_center();
    assert!(
        (after - before).length() > 200.0,
        "the view moved from {before:?} to {after:?}"
    );
}
