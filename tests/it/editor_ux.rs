//! The editor as a look-dev artist meets it (issue 21): search that finds what is typed, find
//! node, errors you cannot miss and a quiet state for what is merely incomplete, the inspector's
//! filter, and a breakdown whose rows stay put.

use crate::common;
use crate::editor::{focused_text_input, open};
use atelier::editor::EditorApp;
use atelier::editor::canvas::CanvasAction;
use atelier::editor::palette;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};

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
    // Art direction folded, so the breakdown's rows are in view.
    h.get_by_label("Art direction").click();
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
    // (The editor's layout and recent files are kept there too.)
    let left: Vec<_> = std::fs::read_dir(recovery.path())
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| !p.ends_with("editor.ron"))
                .collect()
        })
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

#[test]
fn arrange_fits_the_graph_in_the_canvas_with_titles_readable_on_screen() {
    let (mut h, _d) = open("graphs/oil.ron");
    h.run_steps(3);
    // The breakdown's rows and the inspector's parameters are named like the nodes: the side
    // panels go, and the canvas has the window.
    h.get_by_label("◨ viewer").click();
    h.get_by_label("◧ inspector").click();
    h.run_steps(12);
    h.get_by_label("Arrange").click();
    h.run_steps(8);
    let canvas = h.state().canvas();
    let screen = canvas.screen_rect().expect("the canvas is drawn");
    let zoom = canvas.zoom();
    for (id, node) in &h.state().doc().graph().nodes {
        let corner = canvas.to_screen(egui::pos2(node.pos.0, node.pos.1));
        assert!(
            screen.contains(corner),
            "`{id}` at {corner:?} is outside the canvas {screen:?} (zoom {zoom})"
        );
    }
    // Every node's title is drawn at least 10 points high on screen, at any zoom.
    let mut titles = 0;
    for id in h.state().doc().graph().nodes.keys() {
        // Titles only (far) or "id (kind)" (near).
        // A label's text is its accesskit value.
        let Some(label) = h.query_all_by_role(egui::accesskit::Role::Label).find(|n| {
            let text = n.accesskit_node().value().unwrap_or_default();
            text == *id || text.starts_with(&format!("{id} ("))
        }) else {
            continue;
        };
        let r = label.rect();
        let height = (canvas.to_screen(r.max) - canvas.to_screen(r.min)).y;
        assert!(
            height >= 9.5,
            "`{id}`'s title is {height} points high at zoom {zoom}"
        );
        titles += 1;
    }
    assert!(titles >= 10, "{titles} titles found");
}

#[test]
fn f_frames_the_selected_node() {
    let (mut h, _d) = open("graphs/oil.ron");
    h.run_steps(3);
    h.state_mut()
        .canvas_mut()
        .look_at(egui::pos2(-3000.0, -3000.0), 0.3);
    h.run_steps(2);
    h.state_mut()
        .canvas_action(CanvasAction::Focus("strokes".to_string()));
    let node = h.state().doc().graph().nodes["strokes"].pos;
    let graph = h.state().doc().graph().clone();
    h.state_mut()
        .canvas_mut()
        .frame_nodes(&graph, &["strokes".to_string()]);
    h.run_steps(3);
    let canvas = h.state().canvas();
    let screen = canvas.screen_rect().expect("drawn");
    let corner = canvas.to_screen(egui::pos2(node.0, node.1));
    assert!(screen.contains(corner), "{corner:?} not in {screen:?}");
    assert!(
        canvas.zoom() >= 0.9,
        "framed one node at zoom {}",
        canvas.zoom()
    );
    // The key: F with nothing selected shows the whole graph.
    h.state_mut()
        .canvas_mut()
        .look_at(egui::pos2(-3000.0, -3000.0), 0.3);
    h.run_steps(2);
    h.key_press(egui::Key::F);
    h.run_steps(3);
    let canvas = h.state().canvas();
    let corner = canvas.to_screen(egui::pos2(node.0, node.1));
    assert!(canvas.screen_rect().expect("drawn").contains(corner));
}

#[test]
fn a_chord_counts_with_the_modifiers_of_its_key_event_on_a_slow_frame() {
    let (mut h, project, _r) = crate::editor::open_copy("graphs/watercolor.ron");
    edit(&mut h);
    // Ctrl was released before the frame ended: only the key event knows it was held.
    for pressed in [true, false] {
        h.event(egui::Event::Key {
            key: egui::Key::S,
            physical_key: None,
            pressed,
            repeat: false,
            modifiers: egui::Modifiers::COMMAND,
        });
    }
    h.run();
    assert!(!h.state().doc().is_dirty(), "Ctrl+S saved");
    let saved = atelier::graph::load(project.path().join("graphs/watercolor.ron")).expect("saved");
    assert_eq!(
        saved.exposed["edge_darkening"].default,
        atelier::graph::ParamValue::Number(2.0)
    );
}

#[test]
fn shift_a_adds_a_node_that_follows_the_pointer_until_a_click_in_one_undo_step() {
    let (mut h, _d) = open("graphs/soft_glow.ron");
    h.run_steps(3);
    let before = h.state().doc().graph().clone();
    let screen = h.state().canvas().screen_rect().expect("drawn");
    let first = screen.lerp_inside(egui::vec2(0.4, 0.7));
    h.hover_at(first);
    h.run();
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::A);
    h.run();
    focused_text_input(&h).type_text("gauss");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    let id = h
        .state()
        .placing()
        .expect("the new node follows the pointer")
        .to_string();
    let pos = |h: &Harness<'static, EditorApp>| {
        let p = h.state().doc().graph().nodes[&id].pos;
        egui::pos2(p.0, p.1)
    };
    let start = pos(&h);
    let second = screen.lerp_inside(egui::vec2(0.6, 0.5));
    h.hover_at(second);
    h.run_steps(2);
    let moved = pos(&h) - start;
    let zoom = h.state().canvas().zoom();
    let expected = (second - first) / zoom;
    assert!(
        (moved - expected).length() < 2.0,
        "moved {moved:?}, the pointer {expected:?} (graph points)"
    );
    crate::editor::click_at(&mut h, second);
    assert!(h.state().placing().is_none(), "the click put it down");
    h.hover_at(first);
    h.run_steps(2);
    assert!(
        (pos(&h) - (start + expected)).length() < 2.0,
        "it stays where it was put"
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(
        *h.state().doc().graph(),
        before,
        "one undo takes the node away"
    );
    // Escape while placing takes it back at once.
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::A);
    h.run();
    focused_text_input(&h).type_text("gauss");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    assert!(h.state().placing().is_some());
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    assert!(h.state().placing().is_none());
    assert_eq!(*h.state().doc().graph(), before);
}

#[test]
fn a_node_dropped_on_a_wire_is_inserted_into_it_and_undo_takes_it_out() {
    use atelier::graph::SocketRef;
    let (mut h, _d) = open("graphs/soft_glow.ron");
    h.run_steps(3);
    let id = h
        .state_mut()
        .add_node("fxaa", (300.0, 420.0))
        .expect("added");
    h.run_steps(6);
    let before = h.state().doc().graph().clone();
    // The wire blur.color → glow.layer, at its middle.
    let a = crate::editor::pin(&h, "blur", "color", true);
    let b = crate::editor::pin(&h, "glow", "layer", false);
    let middle = a.lerp(b, 0.5);
    // The new node dragged by its header (12 points below its corner) onto the wire.
    let (x, y) = h.state().doc().graph().nodes[&id].pos;
    let grip = h.state().canvas().to_screen(egui::pos2(x + 30.0, y + 12.0));
    crate::editor::drag_with_pointer(&mut h, grip, middle, 4);
    let links: Vec<(String, String)> = h
        .state()
        .doc()
        .graph()
        .links
        .iter()
        .map(|l| (l.from().to_string(), l.to().to_string()))
        .collect();
    let has = |f: &str, t: &str| links.iter().any(|(a, b)| a == f && b == t);
    let input = SocketRef::new(id.clone(), "color").to_string();
    assert!(has("blur.color", &input), "{links:?}");
    assert!(has(&format!("{id}.color"), "glow.layer"), "{links:?}");
    assert!(!has("blur.color", "glow.layer"), "{links:?}");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(
        *h.state().doc().graph(),
        before,
        "one undo: the move and the insertion"
    );
}

#[test]
fn panels_collapse_and_the_layout_is_remembered_for_the_next_session() {
    let recovery = tempfile::tempdir().expect("temp dir");
    let options = || crate::editor::options("graphs/watercolor.ron", recovery.path());
    let mut h = crate::editor::editor(options());
    h.run_steps(3);
    h.get_by_label("viewport picture");
    h.get_by_label("◨ viewer").click();
    h.run_steps(12);
    assert!(
        h.query_by_label("viewport picture").is_none(),
        "the viewer panel is hidden"
    );
    assert!(!h.state().settings().layout.viewer_open);
    let canvas_width = h.state().canvas().screen_rect().expect("drawn").width();
    h.state_mut().on_close();
    drop(h);
    let mut again = crate::editor::editor(options());
    again.run_steps(3);
    assert!(!again.state().settings().layout.viewer_open, "remembered");
    assert!(again.query_by_label("viewport picture").is_none());
    let width = again.state().canvas().screen_rect().expect("drawn").width();
    assert!(
        (width - canvas_width).abs() < 2.0,
        "{width} vs {canvas_width}"
    );
    again.get_by_label("◨ viewer").click();
    again.run_steps(12);
    again.get_by_label("viewport picture");
}

#[test]
fn save_as_and_open_go_through_the_file_dialog_and_recent_files_remember_them() {
    use atelier::editor::dialog::Purpose;
    let (mut h, project, _r) = crate::editor::open_copy("graphs/watercolor.ron");
    edit(&mut h);
    h.get_by_label("Save As…").click();
    h.run_steps(3);
    assert_eq!(h.state().file_dialog(), Some(Purpose::SaveAs));
    // The name field has the focus and proposes the current name.
    focused_text_input(&h);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run();
    focused_text_input(&h).type_text("my_watercolor");
    h.run();
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
    let copy = project.path().join("graphs/my_watercolor.ron");
    assert!(copy.exists(), "{}", copy.display());
    assert!(h.state().doc().path().ends_with("my_watercolor.ron"));
    assert!(!h.state().doc().is_dirty());
    let saved = atelier::graph::load(&copy).expect("loads");
    assert_eq!(saved.scene, "../assets/scenes/still_life.gltf");
    let recent = &h.state().settings().recent;
    assert!(
        recent[0].ends_with("my_watercolor.ron") && recent[1].ends_with("watercolor.ron"),
        "{recent:?}"
    );
    // Open… over an unsaved edit: pick oil.ron in the list, then the prompt asks.
    h.state_mut()
        .apply_change(atelier::editor::inspector::Change::Exposed {
            name: "edge_darkening".to_string(),
            value: atelier::graph::ParamValue::Number(3.0),
        });
    h.run();
    assert!(h.state().doc().is_dirty());
    h.get_by_label("Open…").click();
    h.run_steps(3);
    assert_eq!(h.state().file_dialog(), Some(Purpose::Open));
    h.get_by_label_contains("oil.ron").click();
    h.run();
    // The dialog's own button (egui-file-dialog's label).
    h.get_by_label("🗀  Open").click();
    h.run_steps(2);
    h.get_by_label("Unsaved edits");
    h.get_by_label("Discard").click();
    h.run_steps(2);
    assert!(h.state().doc().path().ends_with("oil.ron"));
    // Recent lists the graphs opened and saved.
    h.get_by_label("Recent").click();
    h.run();
    h.query_all_by_label_contains("my_watercolor.ron")
        .find(|n| n.accesskit_node().role() == egui::accesskit::Role::Button)
        .expect("my_watercolor.ron in Recent")
        .click();
    h.run_steps(2);
    assert!(h.state().doc().path().ends_with("my_watercolor.ron"));
}

#[test]
fn the_art_panel_says_the_paint_is_the_scenes_and_which_graphs_read_each_channel() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.run_steps(3);
    h.get_by_label_contains("Paint, proxies and materials belong to the scene");
    h.get_by_label("paint").click();
    h.run();
    // Which graphs read the pigment map, from the graph files themselves.
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut readers: Vec<String> = std::fs::read_dir(root.join("graphs"))
        .expect("graphs")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .filter(|p| {
            let g = atelier::graph::load(p).expect("a shipped graph loads");
            g.links.iter().any(|l| {
                l.from().socket == "pigment_ctrl" && g.nodes[&l.from().node].kind == "scene"
            })
        })
        .map(|p| p.file_stem().expect("name").to_string_lossy().to_string())
        .collect();
    readers.sort();
    assert!(readers.contains(&"watercolor".to_string()), "{readers:?}");
    let label = format!("pigment.density — pigment_ctrl.b ({})", readers.join(", "));
    h.query_all_by_label("channel")
        .find(|n| n.accesskit_node().role() == egui::accesskit::Role::ComboBox)
        .expect("the channel menu")
        .click();
    h.run();
    h.get_by_label(&label).click();
    h.run();
    let water = atelier::graph::load(root.join("graphs/watercolor.ron")).expect("loads");
    let mut nodes: Vec<String> = water
        .links
        .iter()
        .filter(|l| l.from().socket == "pigment_ctrl")
        .map(|l| l.to().node.clone())
        .collect();
    nodes.sort();
    nodes.dedup();
    h.get_by_label(&format!("read in this graph by {}", nodes.join(", ")));
}

#[test]
fn selecting_a_node_keeps_the_inspector_as_wide_as_it_was() {
    let (mut h, _d) = open("graphs/watercolor.ron");
    h.run_steps(3);
    let width = |h: &Harness<'static, EditorApp>| h.state().settings().layout.inspector_width;
    let canvas =
        |h: &Harness<'static, EditorApp>| h.state().canvas().screen_rect().expect("drawn").left();
    let (before, left) = (width(&h), canvas(&h));
    // Nodes with the widest rows: file paths, colours, enums.
    for node in ["paper", "scene", "filters", "lighting"] {
        h.state_mut()
            .canvas_action(CanvasAction::Focus(node.to_string()));
        h.run_steps(3);
        assert_eq!(width(&h), before, "the inspector widened for `{node}`");
        assert_eq!(canvas(&h), left, "the canvas moved for `{node}`");
    }
}

#[test]
fn a_graph_changed_on_disk_over_unsaved_edits_is_reloaded_only_after_asking() {
    let (mut h, project, _r) = crate::editor::open_copy("graphs/watercolor.ron");
    edit(&mut h);
    let path = project.path().join("graphs/watercolor.ron");
    let mut on_disk = atelier::graph::load(&path).expect("loads");
    on_disk
        .exposed
        .get_mut("edge_darkening")
        .expect("exposed")
        .default = atelier::graph::ParamValue::Number(0.5);
    atelier::graph::save(&on_disk, &path).expect("written by someone else");
    let start = std::time::Instant::now();
    while h.query_by_label("⟳ changed on disk").is_none()
        && start.elapsed() < std::time::Duration::from_secs(10)
    {
        std::thread::sleep(std::time::Duration::from_millis(50));
        h.run_steps(2);
    }
    // The edits are kept until the user chooses.
    assert_eq!(
        h.state().doc().graph().exposed["edge_darkening"].default,
        atelier::graph::ParamValue::Number(2.0)
    );
    h.get_by_label("⟳ changed on disk").click();
    h.run();
    h.get_by_label("Unsaved edits");
    h.get_by_label("Cancel").click();
    h.run();
    assert!(h.state().doc().is_dirty(), "Cancel keeps the edits");
    h.get_by_label("⟳ changed on disk").click();
    h.run();
    h.get_by_label("Discard").click();
    h.run_steps(2);
    assert_eq!(*h.state().doc().graph(), on_disk, "the file's version");
    assert!(h.query_by_label("⟳ changed on disk").is_none());
}

#[test]
fn new_kind_writes_a_kind_that_loads_at_once_and_places_a_node_of_it() {
    let (mut h, project, _r) = crate::editor::open_copy("graphs/soft_glow.ron");
    h.get_by_label("New kind…").click();
    h.run();
    h.get_by_label("kind name").click();
    h.run();
    focused_text_input(&h).type_text("glaze_tint");
    h.run();
    h.get_by_label("Create").click();
    h.run_steps(4);
    let ron = project.path().join("nodes/custom/glaze_tint.ron");
    let wgsl = project.path().join("shaders/custom/glaze_tint.wgsl");
    assert!(ron.exists() && wgsl.exists());
    assert!(h.state().project().registry.get("glaze_tint").is_some());
    let placed: Vec<_> = h
        .state()
        .doc()
        .graph()
        .nodes
        .iter()
        .filter(|(_, n)| n.kind == "glaze_tint")
        .map(|(id, _)| id.clone())
        .collect();
    assert_eq!(placed.len(), 1, "one node of the new kind");
    // It works in the graph: wired between the blur and the glow it renders without error.
    let id = placed[0].clone();
    h.state_mut().canvas_action(CanvasAction::Connect(
        atelier::graph::SocketRef::new("blur", "color"),
        atelier::graph::SocketRef::new(id.clone(), "color"),
    ));
    h.state_mut().canvas_action(CanvasAction::Connect(
        atelier::graph::SocketRef::new(id.clone(), "color"),
        atelier::graph::SocketRef::new("glow", "layer"),
    ));
    h.run_steps(4);
    assert!(
        h.state().node_errors().is_empty(),
        "{:?}",
        h.state().node_errors()
    );
    assert!(
        h.state()
            .plan()
            .is_some_and(|p| p.passes.iter().any(|p| p.node == id)),
        "the new kind's pass runs"
    );
    // One undo takes the node away; the files stay (they are the project's now).
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(3);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(3);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(3);
    assert!(!h.state().doc().graph().nodes.contains_key(&id));
    // The same name again is refused in the form, naming the file.
    h.get_by_label("New kind…").click();
    h.run();
    h.get_by_label("kind name").click();
    h.run();
    focused_text_input(&h).type_text("glaze_tint");
    h.run();
    h.get_by_label("Create").click();
    h.run_steps(2);
    h.get_by_label_contains("glaze_tint.ron exists already");
}

#[test]
fn the_timeline_offers_the_scenes_clips_and_plays_the_one_chosen() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = crate::common::two_clip_scene(dir.path());
    let mut o = crate::editor::options("graphs/soft_glow.ron", dir.path());
    o.scene = Some(scene);
    let mut h = crate::editor::editor(o);
    h.run_steps(3);
    h.state_mut().timeline_mut().set_frame(18);
    h.state_mut()
        .canvas_action(CanvasAction::Focus("blur".to_string()));
    h.run_steps(4);
    let motion = h.state().viewport_image().expect("picture");
    h.query_all_by_label("clip")
        .find(|n| n.accesskit_node().role() == egui::accesskit::Role::ComboBox)
        .expect("the clip menu")
        .click();
    h.run();
    h.get_by_label("only_bounce").click();
    h.run_steps(4);
    let bounce = h.state().viewport_image().expect("picture");
    assert_ne!(motion, bounce, "the chosen clip poses the scene");
}
